"""Lock-step simulated time: the clock moves on only once the whole graph has done what was due.

With ``session.sh --lockstep`` every node (through :func:`rps_common.node_main.spin_node`) runs a
:class:`LockstepAgent`, and each tick of the sim clock has two phases:

1. **reach**: the clock publishes the tick on ``/clock``.  A node's timers on simulated time that
   come due are held back; once the node has the tick and nothing left to run it reports so on
   LOCKSTEP_ACK.
2. **go**: once every node has the tick, the clock publishes it on LOCKSTEP_GO.  Each node then
   runs its held timers, in the order the node made them, and everything follows from them.  The
   clock publishes the next tick once every node has run the go and every message sent on a
   contract topic has been handled by every node that subscribes to it (:class:`LockstepLedger`,
   from the nodes' counts).

So every node has the tick before any message of that tick is sent: the recorder stamps a message
with the time it was sent at, and a node hears it after its own timers of that tick, whatever the
order in which the middleware delivers ``/clock``, the go and the message.  A message that comes
before the node's go (the go is on its way: the sender has had it) waits for it.  A run then
depends on its seed alone, not on how the machine schedules the processes.

A message that never arrives (a best-effort topic can drop one) would hold the clock for ever;
after LOCKSTEP_TIMEOUT_S of wall time the clock moves on anyway and says what it waited for.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from typing import Any

from rps_common import topics

ENV = "RPS_LOCKSTEP"  # set to 1 by session.sh --lockstep for every node it starts
LOCKSTEP_ACK = "/rps/session/lockstep_ack"  # std_msgs/String, JSON: node, t, go (ns), sent, handled
LOCKSTEP_GO = "/rps/session/lockstep_go"  # rosgraph_msgs/Clock: every node has this tick; run it
LOCKSTEP_TIMEOUT_S = 5.0  # wall s a phase may wait for the graph before the clock moves on regardless
GO_POLL_S = 0.001  # wall s between looks for a go that a message showed is on its way
IDLE_SPINS = 2  # empty executor turns in a row that make a node idle: a timer that the clock's last
#   tick made due is sometimes not among the executor's ready work at the first
NOT_COUNTED = frozenset({topics.CLOCK, topics.DIAGNOSTICS})  # the clock itself; diagnostics are
#   sent on wall-clock timers of some nodes, outside simulated time


def enabled() -> bool:
    """Whether this process runs in lock step (session.sh --lockstep)."""
    return os.environ.get(ENV) == "1"


def counted(topic: str) -> bool:
    """Contract topics whose messages the clock waits for."""
    return topic in topics.CONTRACT and topic not in NOT_COUNTED


class LockstepAgent:
    """Holds a node's timers of a tick until its go, counts the node's sent and handled messages,
    and reports them whenever the node is idle."""

    def __init__(self, node: Any) -> None:
        from rclpy.clock import ClockType
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String

        self.node = node
        self._String = String
        self._sim_time = ClockType.ROS_TIME
        self.sent: dict[str, int] = {}
        self.handled: dict[str, int] = {}
        self.go_ns = 0  # the latest tick whose go this node has had
        self.held: dict[int, Any] = {}  # timer callbacks held for the go, by the timer's id
        self.calls = 0  # callbacks run: a drain of the executor that runs none has left it idle
        self._last: tuple | None = None
        self.pub = node.create_publisher(String, LOCKSTEP_ACK, topics.qos_profile(topics.EVENTS))
        self.go_sub = node.create_subscription(Clock, LOCKSTEP_GO, self._on_go, topics.qos_profile(topics.EVENTS))
        self.wrap()

    def now(self) -> int:
        """The node's simulated time (ns)."""
        return self.node.get_clock().now().nanoseconds

    def wrap(self) -> None:
        """Count through every publisher, subscription and timer the node has (again after the
        node made more: each is wrapped once)."""
        for pub in list(self.node.publishers):
            if counted(pub.topic_name) and not getattr(pub, "_rps_counted", False):
                self.sent.setdefault(pub.topic_name, 0)
                pub.publish = self._counting_publish(pub.publish, pub.topic_name)
                pub._rps_counted = True
        for sub in list(self.node.subscriptions):
            if not getattr(sub, "_rps_counted", False):
                if counted(sub.topic_name):
                    self.handled.setdefault(sub.topic_name, 0)
                sub.callback = self._counting_callback(sub.callback, sub.topic_name)
                sub._rps_counted = True
        for timer in list(self.node.timers):
            if not getattr(timer, "_rps_counted", False):
                on_sim_time = timer.clock.clock_type == self._sim_time
                timer.callback = self._held_callback(timer.callback, timer) if on_sim_time else \
                    self._counting_callback(timer.callback, None)  # fmt: skip
                timer._rps_counted = True

    def _counting_publish(self, publish, topic: str):
        def counting(msg) -> None:
            publish(msg)
            self.sent[topic] += 1

        return counting

    def _counting_callback(self, callback, topic: str | None):
        def counting(*args):
            self.calls += 1
            if topic is not None and topic in self.handled:
                self.await_go()
            try:
                return callback(*args)
            finally:
                if topic is not None and topic in self.handled:
                    self.handled[topic] += 1

        return counting

    def _held_callback(self, callback, timer: Any):
        def held(*args):
            self.calls += 1
            if self.go_ns >= self.now():
                return callback(*args)
            self.held[id(timer)] = lambda: callback(*args)
            return None

        return held

    def _on_go(self, msg: Any) -> None:
        self.go_ns = max(self.go_ns, msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)
        self.run_held()

    def await_go(self) -> None:
        """Before a counted message is handled: if this tick's go has not come yet, it is on its
        way (the message's sender has had it), so take it and run the node's own timers of the
        tick first.  The node reports that it has the tick before it waits, since the clock sends
        the go only once every node has."""
        self.run_due_timers()
        if self.go_ns < self.now():
            self.report()
            deadline = time.monotonic() + LOCKSTEP_TIMEOUT_S
            while self.go_ns < self.now() and time.monotonic() < deadline:
                taken = self._take(self.go_sub)
                if taken is None:
                    time.sleep(GO_POLL_S)
                else:
                    self.calls += 1
                    self.go_ns = max(self.go_ns, taken.clock.sec * 1_000_000_000 + taken.clock.nanosec)
            if self.go_ns < self.now():
                self.node.get_logger().warning(f"lock step: no go for t = {self.now() * 1e-9:.2f} s after "
                                               f"{LOCKSTEP_TIMEOUT_S:g} s; the message is handled without")  # fmt: skip
        self.run_held()

    @staticmethod
    def _take(sub: Any) -> Any:
        with sub.handle:
            taken = sub.handle.take_message(sub.msg_type, sub.raw)
        return None if taken is None else taken[0]

    def run_held(self) -> None:
        """Once the go has come: run the held timer callbacks in the order the node made the
        timers, as the executor would have."""
        if self.go_ns < self.now() or not self.held:
            return
        order = {id(timer): i for i, timer in enumerate(self.node.timers)}
        held, self.held = self.held, {}
        for key in sorted(held, key=lambda k: order.get(k, len(order))):
            held[key]()

    def run_due_timers(self) -> None:
        """Fire every timer of the node that is due now, as the executor would (held until the go
        if it runs on simulated time): a timer that the clock's tick made due is sometimes not
        among the executor's ready work in the turn that applied the tick."""
        for timer in list(self.node.timers):
            try:
                if timer.is_canceled() or not timer.is_ready():
                    continue
                with timer.handle:
                    timer.handle.call_timer()
            except Exception:  # noqa: BLE001 - a timer destroyed meanwhile: the executor skips it too
                continue
            timer.callback()

    def drain_and_report(self, executor: Any) -> None:
        """Run what is ready until nothing is, then report the counts, the time reached and the
        go had (only when they changed)."""
        self.wrap()
        idle = 0
        while idle < IDLE_SPINS:
            before = self.calls
            executor.spin_once(timeout_sec=0.0)
            self.run_due_timers()
            self.run_held()
            idle = idle + 1 if self.calls == before else 0
        self.wrap()
        self.report()

    def report(self) -> None:
        """Publish the counts, the time reached and the go had, if they changed since the last."""
        now = self.now()
        state = (now, self.go_ns, tuple(sorted(self.sent.items())), tuple(sorted(self.handled.items())))
        if state != self._last:
            self._last = state
            report = {"node": self.node.get_name(), "t": now, "go": self.go_ns, "sent": self.sent,
                      "handled": self.handled}  # fmt: skip
            self.pub.publish(self._String(data=json.dumps(report)))


@dataclass
class LockstepLedger:
    """The latest report of each node, and where the graph stands with a tick."""

    expected: list[str]
    reports: dict[str, dict] = field(default_factory=dict)

    def add(self, text: str) -> None:
        """One report (LOCKSTEP_ACK's JSON); a malformed one is ignored."""
        try:
            report = json.loads(text)
            name, t, go = str(report["node"]), int(report["t"]), int(report["go"])
            sent = {str(k): int(v) for k, v in report["sent"].items()}
            handled = {str(k): int(v) for k, v in report["handled"].items()}
        except (ValueError, KeyError, TypeError, AttributeError):
            return
        self.reports[name] = {"t": t, "go": go, "sent": sent, "handled": handled}

    def not_reached(self, t_ns: int) -> list[str]:
        """The nodes that do not have tick ``t_ns`` yet.  Empty: the go may be sent."""
        return [n for n in self.expected if n not in self.reports or self.reports[n]["t"] < t_ns]

    def waiting_for(self, t_ns: int) -> list[str]:
        """What keeps the graph from being done with tick ``t_ns``: nodes that have not run its go,
        and topics with messages sent that a subscriber has not handled yet.  Empty: done."""
        waiting = [n for n in self.expected if n not in self.reports or self.reports[n]["go"] < t_ns]
        sent: dict[str, int] = {}
        for report in self.reports.values():
            for topic, n in report["sent"].items():
                sent[topic] = sent.get(topic, 0) + n
        for name, report in self.reports.items():
            for topic, n in report["handled"].items():
                if n < sent.get(topic, 0):
                    waiting.append(f"{name} on {topic} ({n} of {sent[topic]} handled)")
        return waiting
