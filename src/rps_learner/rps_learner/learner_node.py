"""``ros2 run rps_learner learner``: the RCHP network (or another rule, ``-p rule:=NAME``) on the
robot loop.

Steps the network every dt = 200 ms of ROS time (sim time under ``use_sim_time``), forms the
stimulus from ``/rps/robot_move`` and ``/rps/tutor_move`` of the current trial, publishes
``/rps/answer``, sums ``/rps/reward`` into the modulation, and publishes its state on
``/rps/learner/{pathways,output_activity,modulation,thresholds}``.  Every model value is a
declared parameter with its range (``src/rps_learner/config/learner.yaml`` sets them); a bad message is
dropped with a rate-limited warning and counted on ``/diagnostics``.
"""

from __future__ import annotations

import dataclasses
import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.node_health import InputHealth
from rps_common.node_log import session_info
from rps_common.node_main import spin_node
from rps_common.protocol import PROTOCOL_RANGES, TrialProtocol
from rps_common.ros_params import ParameterValueError, declare
from rps_common.vocabulary import N_ACTIONS, N_STIMULI, Move, Outcome, stimulus_moves, table_cell
from std_msgs.msg import Float32, Float32MultiArray, MultiArrayDimension, String

from rps_common import topics
from rps_learner.learner_loop import LearnerLoop
from rps_learner.learners import Learner, load_learner, make_learner
from rps_learner.network import StateFileError
from rps_learner.params import PARAM_CHOICES, PARAM_RANGES, LearnerParams

EPISODE_GAP_S = 1.0  # s without reward that end a feedback episode (a touch sends 50 Hz messages)
MAX_CATCH_UP_STEPS = 50  # steps taken at most per timer tick when ROS time jumps ahead (10 s)
PROTOCOL_FIELDS = ("input_duration", "readout_window", "feedback_duration")


def matrix_msg(values, rows: int, cols: int, row_label: str, col_label: str) -> Float32MultiArray:
    """A row-major Float32MultiArray with its layout."""
    msg = Float32MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label=row_label, size=rows, stride=rows * cols),
        MultiArrayDimension(label=col_label, size=cols, stride=cols),
    ]
    msg.data = [float(v) for v in values]
    return msg


GAME_SIZES = {"n_inputs": (N_STIMULI, N_STIMULI), "n_outputs": (N_ACTIONS, N_ACTIONS)}  # the stimulus
#   index and the answer words fix them for the game; the network itself takes any


class LearnerNode(Node):
    """Thin ROS shell around :class:`LearnerLoop`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("learner", **kwargs)
        defaults = LearnerParams()
        values = {}
        for field in dataclasses.fields(LearnerParams):
            default = getattr(defaults, field.name)
            lo, hi = GAME_SIZES.get(field.name) or PARAM_RANGES.get(field.name, (None, None))
            values[field.name] = declare(self, field.name, default, f"learner model value {field.name}", lo=lo, hi=hi,
                                         choices=PARAM_CHOICES.get(field.name))  # fmt: skip
        try:
            params = LearnerParams.from_mapping(values)
        except ValueError as exc:
            raise ParameterValueError(f"node 'learner': {exc}") from None
        proto_defaults = TrialProtocol()
        proto = {
            n: declare(self, n, getattr(proto_defaults, n), f"trial timing {n} (s)",
                       lo=PROTOCOL_RANGES[n][0], hi=PROTOCOL_RANGES[n][1])
            for n in PROTOCOL_FIELDS
        }
        seed = declare(self, "seed", 0, "seed of the network (connectivity, groups, noise)", lo=0, hi=2**31 - 1)
        self.pathways_every = declare(
            self, "pathways_every", 1.0, "s between /rps/learner/pathways messages", lo=0.2, hi=600.0
        )
        self.checkpoint_path = declare(
            self, "checkpoint_path", "", "file the whole learner state is saved to ('' = none)"
        )
        resume = declare(self, "resume", False, "start from checkpoint_path instead of a new network")
        protocol = dataclasses.replace(proto_defaults, **proto)
        try:
            protocol.validate()
        except ValueError as exc:
            raise ParameterValueError(f"node 'learner': {exc}") from None
        net = self._network(params, seed, resume)
        net.compile_kernels()  # before the subscriptions: the session's monitor counts this node up
        #   once it subscribes (rps_session.monitor_node.READY_SUBSCRIPTION), and the clock then starts
        self.loop = LearnerLoop(net, protocol)
        self.feedback_episodes = int(net.saved_extra.get("feedback_episodes", 0))  # ended, all time
        self.loop.trial = int(net.saved_extra.get("trial", -1))
        self.last_checkpoint: tuple[int, str] | None = None  # (step, state digest) of the last one written
        where = f"checkpoints to {self.checkpoint_path}" if self.checkpoint_path else "no checkpoints"
        self.get_logger().info(f"rule {net.params.rule}, seed {seed}, {where}")
        self.health = InputHealth(self, "rps_learner/learner", "rchp_network")
        self.counts = self.health.counts
        qos = topics.qos_profile
        self.pub_answer = self.create_publisher(String, topics.ANSWER, qos(topics.ANSWER))
        self.pub_pathways = self.create_publisher(
            Float32MultiArray, topics.LEARNER_PATHWAYS, qos(topics.LEARNER_PATHWAYS)
        )
        self.pub_activity = self.create_publisher(
            Float32MultiArray, topics.LEARNER_OUTPUT_ACTIVITY, qos(topics.LEARNER_OUTPUT_ACTIVITY)
        )
        self.pub_modulation = self.create_publisher(Float32, topics.LEARNER_MODULATION, qos(topics.LEARNER_MODULATION))
        self.pub_thresholds = self.create_publisher(
            Float32MultiArray, topics.LEARNER_THRESHOLDS, qos(topics.LEARNER_THRESHOLDS)
        )
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos(topics.DIAGNOSTICS))
        self.create_subscription(String, topics.ROBOT_MOVE, self.on_robot_move, qos(topics.ROBOT_MOVE))
        self.create_subscription(String, topics.TUTOR_MOVE, self.on_tutor_move, qos(topics.TUTOR_MOVE))
        self.create_subscription(Float32, topics.REWARD, self.on_reward, qos(topics.REWARD))
        self._last_tick = None
        self._reward_quiet_steps: int | None = None
        self._checkpoint_due = False
        self._steps_since_pathways = 0
        self.create_timer(params.dt, self.on_tick)
        self.create_timer(2.0, self.publish_diagnostics)

    def _network(self, params: LearnerParams, seed: int, resume: bool) -> Learner:
        """A new learner of ``params.rule``, or the checkpointed one, whatever its rule (refusing a
        damaged or foreign file)."""
        if not resume:
            return make_learner(params, seed=seed)
        if not self.checkpoint_path:
            raise ParameterValueError("parameter 'resume' of node 'learner': needs 'checkpoint_path'")
        try:
            net = load_learner(self.checkpoint_path)
        except StateFileError as exc:
            raise ParameterValueError(
                f"parameter 'checkpoint_path' of node 'learner': refusing to resume: {exc}"
            ) from None
        if net.params != params:
            differ = [k for k, v in params.to_dict().items() if net.params.to_dict()[k] != v]
            self.get_logger().warning(f"resumed state keeps its own model values; the parameters differ in {differ}")
        self.get_logger().info(
            f"resumed from {self.checkpoint_path} at t = {net.time:.1f} s, step {net.step_count}, "
            f"state {net.state_digest()}"
        )
        return net

    def checkpoint(self) -> bool:
        """Save the whole learner state atomically (temp file, fsync, rename), then acknowledge it
        in the log and on /diagnostics with its step and state digest.  A failed write (a full
        disk, say) is a warning: the previous checkpoint stays whole and learning goes on."""
        if not self.checkpoint_path:
            return False
        net = self.loop.net
        extra = {"feedback_episodes": self.feedback_episodes, "trial": self.loop.trial}
        try:
            net.save(self.checkpoint_path, extra=extra)
        except OSError as exc:
            self.counts["checkpoint_failed"] += 1
            self.get_logger().warning(
                f"checkpoint at t = {net.time:.1f} s not written ({exc.strerror or exc}): "
                f"{self.checkpoint_path} keeps the previous one; learning goes on"
            )
            return False
        self.counts["checkpoints"] += 1
        self.last_checkpoint = (net.step_count, net.state_digest())
        self.get_logger().info(
            f"checkpoint after {self.feedback_episodes} feedback episodes: step {net.step_count}, "
            f"state {self.last_checkpoint[1]}"
        )
        return True

    def destroy_node(self) -> None:
        """Checkpoint on shutdown, then go."""
        if self.checkpoint():
            self.get_logger().info(f"final checkpoint: {self.checkpoint_path} (t = {self.loop.time:.1f} s)")
        elif self.checkpoint_path:
            self.get_logger().error(f"the final checkpoint was not written: {self.checkpoint_path} is older")
        super().destroy_node()

    # ------------------------------------------------------------------ input
    def _move(self, msg: String, topic: str) -> Move | None:
        try:
            return Move.from_word(msg.data)
        except ValueError as exc:
            self.health.reject("bad_move", f"dropped {topic} message: {exc}")
            return None

    def on_robot_move(self, msg: String) -> None:
        move = self._move(msg, topics.ROBOT_MOVE)
        if move is not None:
            self.loop.on_robot_move(int(move))

    def on_tutor_move(self, msg: String) -> None:
        move = self._move(msg, topics.TUTOR_MOVE)
        if move is not None and not self.loop.on_tutor_move(int(move)):
            self.health.reject("unpaired_tutor_move", f"dropped tutor move {move.word!r}: no trial waiting for it")

    def on_reward(self, msg: Float32) -> None:
        try:
            self.loop.on_reward(float(msg.data))
        except ValueError as exc:
            self.health.reject("bad_reward", f"dropped reward: {exc}")

    # ------------------------------------------------------------------ time
    def on_tick(self) -> None:
        """Advance as many steps as ROS time has moved on (one in the normal case)."""
        now = self.get_clock().now().nanoseconds * 1e-9
        if self._last_tick is None or now < self._last_tick:
            if self._last_tick is not None:
                self.health.reject(
                    "clock_backwards", f"ROS time jumped back by {self._last_tick - now:.3f} s; re-synchronised"
                )
            self._last_tick = now - self.loop.dt
        n = int((now - self._last_tick) / self.loop.dt + 1e-6)
        if n <= 0:
            return
        self._last_tick += n * self.loop.dt
        for _ in range(min(n, MAX_CATCH_UP_STEPS)):
            self.step_once()
        if self._checkpoint_due:  # after the tick's last step, so the file is the node's state
            self._checkpoint_due = False
            self.checkpoint()

    def step_once(self) -> None:
        had_reward = self.loop.pending_reward != 0.0
        answer = self.loop.step()
        # a feedback episode ends when no reward has come for EPISODE_GAP_S: checkpoint then
        if had_reward:
            self._reward_quiet_steps = 0
        elif self._reward_quiet_steps is not None:
            self._reward_quiet_steps += 1
            if self._reward_quiet_steps * self.loop.dt >= EPISODE_GAP_S:
                self._reward_quiet_steps = None
                self.feedback_episodes += 1
                self._checkpoint_due = True
        if answer is not None:
            word = Outcome(answer.action).word
            self.pub_answer.publish(String(data=word))
            robot, tutor = stimulus_moves(answer.stimulus)
            session_info(self, f"trial {answer.trial}: robot {robot.word}, tutor {tutor.word} "
                               f"(stimulus {table_cell(answer.stimulus)}), answer {word}")  # fmt: skip
        net = self.loop.net
        self.pub_activity.publish(matrix_msg(net.output_activity(), 1, net.params.n_outputs, "sample", "output_group"))
        self.pub_modulation.publish(Float32(data=float(net.modulation)))
        hi, lo = net.thresholds
        rc, rd = net.rates()
        self.pub_thresholds.publish(
            matrix_msg([hi, lo, rc, rd], 1, 4, "sample", "theta_hi,theta_lo,rate_corr,rate_decorr")
        )
        self._steps_since_pathways += 1
        if answer is not None or self._steps_since_pathways * net.params.dt >= self.pathways_every:
            self._steps_since_pathways = 0
            p = net.params
            self.pub_pathways.publish(matrix_msg(net.pathways().ravel(), p.n_inputs, p.n_outputs, "stimulus", "action"))

    def publish_diagnostics(self) -> None:
        """Counters of rejected input and of the loop's events on /diagnostics."""
        extra = {**{f"loop_{k}": v for k, v in self.loop.counts.items()}, "time_s": round(self.loop.time, 1),
                 "feedback_episodes": self.feedback_episodes}  # fmt: skip
        if self.last_checkpoint is not None:
            extra["checkpoint_step"], extra["checkpoint_state"] = self.last_checkpoint
        self.pub_diag.publish(self.health.diagnostics(extra))


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_learner learner``."""
    return spin_node(LearnerNode, args, "learner")


if __name__ == "__main__":
    sys.exit(main())
