"""``ros2 run rps_tutor_sim sim_clock``: ``/clock`` running ``speedup`` times faster than the wall.

Publishes simulated time in steps of ``step`` s, ``speedup / step`` times per wall second, so
nodes started with ``use_sim_time:=true`` run the session faster than real time.  This node
itself runs on the wall clock (it must not be started with ``use_sim_time``).  With ``hold`` it
publishes its first tick until the session's start barrier opens (rps_common.start_barrier).
"""

from __future__ import annotations

import sys
import time

from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from rps_common.lockstep import LOCKSTEP_ACK, LOCKSTEP_GO, LOCKSTEP_TIMEOUT_S, LockstepLedger
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare
from std_msgs.msg import String

from rps_common import topics


class SimClockNode(Node):
    """The session's clock."""

    def __init__(self, **kwargs) -> None:
        super().__init__("sim_clock", **kwargs)
        if self.get_parameter("use_sim_time").value:
            raise ParameterValueError("node 'sim_clock': parameter 'use_sim_time' must be false (it makes the clock)")
        self.speedup = declare(self, "speedup", 10.0, "simulated seconds per wall second", lo=0.01, hi=1000.0)
        # 0.05 s: at 10x that is 200 /clock messages per wall second to every node, which two
        # cores carry; 0.01 s (1000 per second) starved the graph.  Timers faster than 20 Hz of
        # simulated time (skin, joint states) then fire once per tick and catch up in it.
        self.step = declare(self, "step", 0.05, "s of simulated time per /clock message", lo=0.001, hi=1.0)
        self.t_sim = declare(self, "start", 0.0, "simulated time of the first /clock (s)", lo=0.0, hi=1e9)
        self.held = declare(self, "hold", False, "publish the first tick until /rps/session/start, then run")
        if self.held:  # the first tick must read above 0: a node's clock reads 0 until it has one
            self.t_sim = max(self.t_sim, self.step)
            latched = topics.qos_profile(topics.BARRIER_QOS)
            self.create_subscription(String, topics.SESSION_START, self.on_start, latched)
        self.lockstep = declare(self, "lockstep", False,
                                "advance only once every node of lockstep_nodes has done what was due "
                                "(rps_common.lockstep)")  # fmt: skip
        names = declare(self, "lockstep_nodes", [""], "the nodes the lock-step clock waits for")
        self.ledger = LockstepLedger([n for n in names if n])
        self._tick_since = time.monotonic()
        if self.lockstep:
            if not self.ledger.expected:
                raise ParameterValueError("node 'sim_clock': parameter 'lockstep_nodes' must name the nodes "
                                          "to wait for")  # fmt: skip
            self.create_subscription(String, LOCKSTEP_ACK, self.on_report, topics.qos_profile(topics.EVENTS))
        self.go_sent = False  # lock step: whether this tick's go has been sent
        self.go_pub = self.create_publisher(Clock, LOCKSTEP_GO, topics.qos_profile(topics.EVENTS))
        self.pub = self.create_publisher(Clock, topics.CLOCK, topics.qos_profile(topics.CLOCK))
        self._wall0 = time.monotonic()
        self._sim0 = self.t_sim
        self.create_timer(self.step / self.speedup, self.tick)

    def on_start(self, _msg: String) -> None:
        """Every node has seen the held tick: run from it."""
        if self.held:
            self.held = False
            self.go_sent = self.lockstep  # the held tick's go went out with it
            self._wall0 = self._tick_since = time.monotonic()
            self.get_logger().info(f"clock runs from t = {self._sim0:.3f} s")

    def tick(self) -> None:
        """Publish the simulated time that corresponds to the wall time elapsed (no drift), or the
        first tick while held; in lock step, the tick the graph is at (again: a node that missed
        it on the best-effort topic gets it now), moving on once the graph is done with it."""
        if self.lockstep and not self.held:
            self._lockstep_step(on_timer=True)
            return
        if not self.held:
            self.t_sim = self._sim0 + (time.monotonic() - self._wall0) * self.speedup
        self._publish(self.pub)
        if self.lockstep:  # held: the first tick is run as it comes, so that nodes get ready for the start
            self._publish(self.go_pub)

    def on_report(self, msg: String) -> None:
        """A node's lock-step report: the graph may now be ready for the go or the next tick."""
        self.ledger.add(msg.data)
        if self.lockstep and not self.held:
            self._lockstep_step(on_timer=False)

    def _held_back(self, waiting: list[str], regardless: str, on_timer: bool) -> bool:
        """Whether the graph holds this phase back (the timer publishes the tick again meanwhile);
        past LOCKSTEP_TIMEOUT_S it no longer does, and the wait is logged."""
        if not waiting:
            return False
        if time.monotonic() - self._tick_since < LOCKSTEP_TIMEOUT_S:
            if on_timer:
                self._publish(self.pub)
            return True
        self.get_logger().warning(f"lock step: t = {self.t_sim:.2f} s waited {LOCKSTEP_TIMEOUT_S:g} s for "
                                  f"{', '.join(waiting[:4])}{regardless}")  # fmt: skip
        return False

    def _publish(self, pub) -> None:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = topics.seconds_to_stamp(self.t_sim)
        pub.publish(msg)

    def _lockstep_step(self, on_timer: bool) -> None:
        """Send the go once every node has the tick, and the next tick once the graph is done with
        this one (never ahead of the wall time at the speed-up); after LOCKSTEP_TIMEOUT_S in a
        phase, go on regardless and say what was waited for."""
        t_ns = round(self.t_sim * 1e9)
        if not self.go_sent:
            if self._held_back(self.ledger.not_reached(t_ns), " to have the tick; go regardless", on_timer):
                return
            self.go_sent = True
            self._tick_since = time.monotonic()
            self._publish(self.go_pub)
            return
        if self._sim0 + (time.monotonic() - self._wall0) * self.speedup < self.t_sim + self.step:
            if on_timer:
                self._publish(self.pub)
            return
        if self._held_back(self.ledger.waiting_for(t_ns), "; moving on", on_timer):
            return
        self.t_sim = round(self.t_sim + self.step, 9)
        self._tick_since = time.monotonic()
        self.go_sent = False
        self._publish(self.pub)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_tutor_sim sim_clock``."""
    return spin_node(SimClockNode, args, "sim_clock")


if __name__ == "__main__":
    sys.exit(main())
