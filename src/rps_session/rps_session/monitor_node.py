"""``ros2 run rps_session monitor``: live progress of a session, and its end.

Waits until the nodes named in ``wait_for`` are up (then touches ``ready_file``, the session
script's cue to start the clock), prints one line per trial (moves, answer, verdict, errors so
far: against the move the simulated tutor showed where it says, else the perceived one) and one
per touch (its total, its length and how long after its answer it came:
:mod:`rps_session.touches`), and exits ``duration`` seconds of ROS time after that (simulated,
or wall-clock in a live session).  The bag's trial table (:mod:`rps_session.trial_table`) is
the reference; these lines are the same rules, live.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.files import atomic_write_bytes
from rps_common.node_health import InputHealth
from rps_common.node_main import spin_node
from rps_common.protocol import PAIR_WINDOW
from rps_common.ros_params import declare
from rps_common.start_barrier import REPEAT_S, ClockSeenLog
from std_msgs.msg import Float32, String

from rps_common import topics
from rps_session.touches import Touch, TouchSegmenter
from rps_session.trial_table import MOVE_LEAD_S, verdict

READY_SETTLE_S = 1.0  # wall s between seeing every node and subscription and starting the clock
BARRIER_REPORT_S = 10.0  # wall s between lines naming the nodes whose clock does not run yet
READY_SUBSCRIPTION = {  # a node's name shows in the graph as soon as it is made, before its set-up
    "gesture": topics.CAMERA_LEFT,  # (the gesture classifier compiles its kernels, 50 s on a cold
    "learner": topics.REWARD,  #   numba cache on a slow machine); it is up once it subscribes to
    "skin_reader": topics.SKIN_RIGHT_FOREARM,  #  this topic, the last thing each of these does
    "tutor": topics.JOINT_STATES,
}


class MonitorNode(Node):
    """Follows the game topics and prints a line per trial."""

    def __init__(self, **kwargs) -> None:
        super().__init__("monitor", **kwargs)
        self.duration = declare(self, "duration", 1200.0, "s of ROS time from the start until the end", lo=1.0, hi=1e7)
        self.wait_for = declare(self, "wait_for", [""], "node names that must be up before the clock starts")
        self.up_file = declare(self, "up_file", "", "file touched once every node is up (the cue to start the clock)")
        self.ready_file = declare(self, "ready_file", "", "file touched once the session starts")
        self.clock_barrier = declare(self, "clock_barrier", False,
                                     "start the session only once every node has seen the held clock "
                                     "(rps_common.start_barrier)")  # fmt: skip
        self.end_file = declare(self, "end_file", "", "file the session time at the end is written to (s)")
        qos = topics.qos_profile
        self.create_subscription(String, topics.ROBOT_MOVE, self.on_robot, qos(topics.ROBOT_MOVE))
        self.create_subscription(String, topics.TUTOR_MOVE, self.on_tutor, qos(topics.TUTOR_MOVE))
        self.create_subscription(String, topics.ANSWER, self.on_answer, qos(topics.ANSWER))
        self.create_subscription(Float32, topics.REWARD, self.on_reward, qos(topics.REWARD))
        self.create_subscription(String, topics.TUTOR_SIM_SHOWN_MOVE, self.on_shown, qos(topics.TUTOR_SIM_SHOWN_MOVE))
        self.trial = -1
        self.robot = self.tutor = self.answer = self.shown = None
        self.t_go = 0.0
        self._pending_shown: tuple[float, str] | None = None  # a shown move heard just before its "go"
        self.last_answer: tuple[int, float] | None = None  # (trial, t) of the latest answer
        self.segmenter = TouchSegmenter()
        self.feedback = 0.0  # signed total of every touch so far
        self.touches = 0
        self.errors = 0
        self.health = InputHealth(self, "rps_session/monitor", "session_monitor")
        self.counts = self.health.counts
        diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, topics.qos_profile(topics.DIAGNOSTICS))
        self.create_timer(2.0, lambda: diag.publish(self.health.diagnostics()))
        self.done = False
        self.ready = False
        self.t_ready = 0.0
        self._settled_at: float | None = None
        self._graph_up = False  # every node and the recorder's subscriptions are seen
        self._barrier_since = 0.0
        self._barrier_report_at = BARRIER_REPORT_S
        self._start_sent = 0.0  # wall time the start was last sent (0: not yet)
        self.clock_seen = ClockSeenLog(self.wait_for)
        latched = topics.qos_profile(topics.BARRIER_QOS)
        self.create_subscription(String, topics.SESSION_CLOCK_SEEN, lambda m: self.clock_seen.heard(m.data), latched)
        self.pub_start = self.create_publisher(String, topics.SESSION_START, latched)
        self.create_timer(0.2, self.check_ready, clock=rclpy.clock.Clock())  # wall clock: works before /clock runs
        self.create_timer(0.1, self.check_end)

    def now(self) -> float:
        """s since the session started: the clock's time less its time when every node was up (0 on
        simulated time, whose clock starts then; the wall-clock time of then in a live session)."""
        return self.get_clock().now().nanoseconds * 1e-9 - self.t_ready

    def check_ready(self) -> None:
        if self.ready:
            clock_held = self.get_clock().now().nanoseconds * 1e-9 <= self.t_ready
            if self._start_sent and clock_held and time.monotonic() - self._start_sent >= REPEAT_S:
                self._send_start()  # the clock has not moved yet: the sim clock may not have heard
            return
        if not self._graph_up:
            self._graph_up = self._graph_settled()
            if not self._graph_up:
                return
            if self.up_file:
                Path(self.up_file).touch()  # the session script's cue to start the clock
            self._barrier_since = time.monotonic()
            if not self.clock_barrier:
                self._start()
            return
        missing = self.clock_seen.missing
        if self.get_clock().now().nanoseconds == 0:
            missing = [*missing, "monitor"]
        if missing:
            waited = time.monotonic() - self._barrier_since
            if waited >= self._barrier_report_at:
                self._barrier_report_at += BARRIER_REPORT_S
                print(f"waiting {waited:.0f} s for the clock to reach: {', '.join(missing)}", flush=True)
            return
        self._start()
        self._send_start()

    def _send_start(self) -> None:
        self._start_sent = time.monotonic()
        self.pub_start.publish(String(data=f"{self.t_ready:.9f}"))

    def _graph_settled(self) -> bool:
        """Every node named in ``wait_for`` is up, with the subscriptions that mark it ready, and
        the recorder itself subscribes to every recorded topic; then one more second."""
        up = {name for name, _ in self.get_node_names_and_namespaces()}
        missing = [n for n in self.wait_for if n and n not in up]
        wanted = [(n, READY_SUBSCRIPTION[n]) for n in self.wait_for if n in READY_SUBSCRIPTION]
        if "record" in self.wait_for:  # the recorder's own subscriptions, or the first messages of
            # the session could go out before it listens (volatile QoS); it records one of the
            # camera's two streams, and a first frame missed loses nothing
            wanted += [("record", t) for t in topics.CONTRACT if t not in topics.CAMERA_STREAMS]
        for node, topic in wanted:
            if node in up and not any(i.node_name == node for i in self.get_subscriptions_info_by_topic(topic)):
                missing.append(f"{node}'s subscription to {topic}")
        if missing:
            self._settled_at = None
            return False
        if self._settled_at is None:  # let endpoint matching finish: one more second
            self._settled_at = time.monotonic()
            return False
        return time.monotonic() - self._settled_at >= READY_SETTLE_S

    def _start(self) -> None:
        self.ready = True
        self.t_ready = self.get_clock().now().nanoseconds * 1e-9
        if self.ready_file:
            Path(self.ready_file).touch()
        names = ", ".join(n for n in self.wait_for if n)
        print(f"all nodes up ({names}); session of {self.duration / 60:.1f} min starts", flush=True)

    def destroy_node(self) -> None:
        """Write the session time reached to ``end_file`` (the session script's minutes)."""
        if self.ready and self.end_file:
            atomic_write_bytes(self.end_file, f"{self.now():.3f}\n".encode())
        super().destroy_node()

    def flush_trial(self) -> None:
        if self.trial < 0:
            return
        verdict_text = "-"
        against = self.shown or self.tutor
        if self.robot and against and self.answer:
            right = verdict(self.robot, against, self.answer)
            verdict_text = "?" if right is None else ("right" if right else "WRONG")
            self.errors += 1 if right is False else 0
        seen = self.tutor or "-"
        if self.shown:
            seen = f"{self.shown}" + ("" if self.tutor == self.shown else f" (read {self.tutor or 'nothing'})")
        moves = f"robot {self.robot or '-':8s} tutor {seen:24s} answer {self.answer or '-':11s}"
        print(f"[t={self.now():7.1f} s] trial {self.trial:3d}: {moves} {verdict_text:5s} | errors so far {self.errors}",
              flush=True)  # fmt: skip

    def print_touches(self, touches: list[Touch]) -> None:
        for touch in touches:
            self.touches += 1
            self.feedback += touch.total
            if self.last_answer is not None and self.last_answer[1] <= touch.onset:
                whose = f"trial {self.last_answer[0]:3d}: touch"
                after = f", {touch.onset - self.last_answer[1]:.1f} s after the answer"
            else:
                whose, after = "touch before any answer:", ""
            print(f"[t={self.now():7.1f} s] {whose} {touch.total:+.2f} on the {touch.side} forearm "
                  f"({touch.length:.1f} s{after})", flush=True)  # fmt: skip

    def on_robot(self, msg: String) -> None:
        self.flush_trial()
        self.trial += 1
        self.t_go = self.now()
        self.robot, self.tutor, self.answer = msg.data, None, None
        pending, self._pending_shown = self._pending_shown, None
        self.shown = pending[1] if pending and self.t_go - pending[0] <= MOVE_LEAD_S else None

    def on_shown(self, msg: String) -> None:
        if self.trial >= 0 and self.shown is None and self.now() - self.t_go <= PAIR_WINDOW:
            self.shown = msg.data
        else:
            self._pending_shown = (self.now(), msg.data)

    def on_tutor(self, msg: String) -> None:
        self.tutor = self.tutor or msg.data

    def on_answer(self, msg: String) -> None:
        if self.answer is None:
            self.answer = msg.data
            self.last_answer = (self.trial, self.now())

    def on_reward(self, msg: Float32) -> None:
        r = float(msg.data)
        if not math.isfinite(r):
            self.health.reject("bad_reward", f"ignored a reward of {r!r}: not finite")
            return
        self.print_touches(self.segmenter.add(self.now(), r))

    def check_end(self) -> None:
        if self.ready:
            self.print_touches(self.segmenter.close(self.now()))
        if self.ready and not self.done and self.now() >= self.duration:
            self.flush_trial()
            self.print_touches(self.segmenter.close())
            self.done = True
            print(f"session over at t = {self.now():.1f} s: {self.trial + 1} trials, {self.errors} errors, "
                  f"{self.touches} touches", flush=True)  # fmt: skip


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_session monitor``: returns when the session is over."""
    return spin_node(MonitorNode, args, "monitor", until=lambda node: node.done)


if __name__ == "__main__":
    sys.exit(main())
