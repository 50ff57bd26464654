"""``ros2 run rps_motion game_driver``: the robot's side of the game loop (a shell around
:class:`rps_motion.game_schedule.GameSchedule`, which decides).

Every 6-12 s (ROS time): "one, two, three, go" on ``/iSpeak``, the arm raised at "one" and
lowered at "go" into the hand configuration of a random move (``/icub/right_arm/command``,
JointTrajectory of the 16 right-arm joints, radians, within the limits), ``/rps/robot_move`` at
"go".  The learner's answer is spoken ("I win" / "you win" / "no one wins"); after the tutor's
touch a happy or sad face goes to ``/icub/face/emotions/in``.  The simulated arm publishes
``/joint_states`` at 50 Hz.
"""

from __future__ import annotations

import sys

import numpy as np
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.node_health import InputHealth
from rps_common.node_log import session_info
from rps_common.node_main import spin_node
from rps_common.protocol import PROTOCOL_RANGES, TrialProtocol
from rps_common.ros_params import ParameterValueError, declare
from rps_common.vocabulary import Outcome
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from rps_common import topics
from rps_motion.choreography import RIGHT_ARM_JOINTS, SimulatedArm
from rps_motion.game_schedule import GameSchedule


class GameDriverNode(Node):
    """Schedules trials and plays the robot's part of each."""

    def __init__(self, **kwargs) -> None:
        super().__init__("game_driver", **kwargs)
        proto = TrialProtocol()
        seed = declare(self, "seed", 0, "seed of the robot's moves and the trial intervals", lo=0, hi=2**31 - 1)
        lo, hi = PROTOCOL_RANGES["interval_min"]
        self.interval_min = declare(self, "interval_min", proto.interval_min, "s, shortest gap between trials",
                                    lo=lo, hi=hi)  # fmt: skip
        lo, hi = PROTOCOL_RANGES["interval_max"]
        self.interval_max = declare(self, "interval_max", proto.interval_max, "s, longest gap between trials",
                                    lo=lo, hi=hi)  # fmt: skip
        rate = declare(self, "joint_state_rate", 50.0, "Hz of the simulated /joint_states", lo=1.0, hi=500.0)
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x726F626F74])))
        try:
            self.schedule = GameSchedule(rng, self.interval_min, self.interval_max)
        except ValueError as exc:
            raise ParameterValueError(f"node 'game_driver': parameters interval_min, interval_max: {exc}") from None
        self.arm = SimulatedArm()
        self.health = InputHealth(self, "rps_motion/game_driver", "icub_right_arm")
        self.counts = self.health.counts
        qos = topics.qos_profile
        self.pub_speech = self.create_publisher(String, topics.SPEECH, qos(topics.SPEECH))
        self.pub_face = self.create_publisher(String, topics.FACE, qos(topics.FACE))
        self.pub_arm = self.create_publisher(JointTrajectory, topics.RIGHT_ARM_COMMAND, qos(topics.RIGHT_ARM_COMMAND))
        self.pub_joints = self.create_publisher(JointState, topics.JOINT_STATES, qos(topics.JOINT_STATES))
        self.pub_move = self.create_publisher(String, topics.ROBOT_MOVE, qos(topics.ROBOT_MOVE))
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos(topics.DIAGNOSTICS))
        self.create_subscription(String, topics.ANSWER, self.on_answer, qos(topics.ANSWER))
        self.create_subscription(Float32, topics.REWARD, self.on_reward, qos(topics.REWARD))
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(2.0, lambda: self.pub_diag.publish(self.health.diagnostics({"trials": self.trial + 1})))

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    @property
    def trial(self) -> int:
        """The current trial (-1 before the first)."""
        return self.schedule.trial

    def on_tick(self) -> None:
        """Publish joint states; start the trial that is due and play the cues that are."""
        t = self.now()
        start, cues = self.schedule.tick(t)
        if start is not None:
            self.pub_face.publish(String(data=start.face))
        for cue in cues:
            self.play(cue, t)
        pos = self.arm.position_at(t)
        msg = JointState(name=list(RIGHT_ARM_JOINTS), position=pos.tolist(), velocity=self.arm.velocity_at(t).tolist())
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_joints.publish(msg)

    def play(self, cue, t: float) -> None:
        if cue.word:
            self.pub_speech.publish(String(data=cue.word))
        if cue.pose is not None:
            self.arm.command(cue.pose, cue.duration, t)
            secs = int(cue.duration)
            point = JointTrajectoryPoint(
                positions=cue.pose.tolist(),
                time_from_start=Duration(sec=secs, nanosec=int(round((cue.duration - secs) * 1e9))),
            )
            traj = JointTrajectory(joint_names=list(RIGHT_ARM_JOINTS), points=[point])
            traj.header.stamp = self.get_clock().now().to_msg()
            self.pub_arm.publish(traj)
        if cue.show_move:
            move = self.schedule.move
            self.pub_move.publish(String(data=move.word))
            session_info(self, f"trial {self.trial}: robot plays {move.word}")

    def on_answer(self, msg: String) -> None:
        """Say the learner's answer, once per trial."""
        try:
            outcome = Outcome.from_word(msg.data)
        except ValueError as exc:
            self.health.reject("bad_answer", f"dropped /rps/answer: {exc}")
            return
        try:
            sentence = self.schedule.answer(outcome)
        except ValueError as exc:
            self.health.reject("unexpected_answer", str(exc))
            return
        self.pub_speech.publish(String(data=sentence))

    def on_reward(self, msg: Float32) -> None:
        """Show a happy or sad face once the tutor's touch of this trial is clear."""
        r = float(msg.data)
        if not np.isfinite(r):
            self.health.reject("bad_reward", f"dropped reward {r!r}: not finite")
            return
        face = self.schedule.reward(r)
        if face is not None:
            self.pub_face.publish(String(data=face))


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_motion game_driver``."""
    return spin_node(GameDriverNode, args, "game_driver")


if __name__ == "__main__":
    sys.exit(main())
