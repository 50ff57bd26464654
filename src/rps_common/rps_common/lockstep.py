"""Lock-step simulated time: the clock moves on only once the whole graph has done what was due.

With ``session.sh --lockstep`` every node (through :func:`rps_common.node_main.spin_node`) runs a
:class:`LockstepAgent`: it counts the messages the node has sent and handled on each contract
topic, and, each time the node's executor has nothing left to run, publishes those counts with
the time it has reached on LOCKSTEP_ACK.  The sim clock keeps a :class:`LockstepLedger` of the
latest report of each node and publishes its next tick only when every node has reached the
current one and every message sent on a topic has been handled by every node that subscribes to
it.  A run then depends on its seed alone, not on how the machine schedules the processes.

A message that never arrives (a best-effort topic can drop one) would hold the clock for ever;
after LOCKSTEP_TIMEOUT_S of wall time the clock moves on anyway and says what it waited for.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any

from rps_common import topics

ENV = "RPS_LOCKSTEP"  # set to 1 by session.sh --lockstep for every node it starts
LOCKSTEP_ACK = "/rps/session/lockstep_ack"  # std_msgs/String, JSON: node, t (ns), sent, handled
LOCKSTEP_TIMEOUT_S = 5.0  # wall s a tick may wait for the graph before the clock moves on regardless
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
    """Counts a node's sent and handled messages and reports them whenever the node is idle."""

    def __init__(self, node: Any) -> None:
        from std_msgs.msg import String

        self.node = node
        self._String = String
        self.sent: dict[str, int] = {}
        self.handled: dict[str, int] = {}
        self.calls = 0  # callbacks run: a drain of the executor that runs none has left it idle
        self._last: tuple | None = None
        self.pub = node.create_publisher(String, LOCKSTEP_ACK, topics.qos_profile(topics.EVENTS))
        self.wrap()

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
                timer.callback = self._counting_callback(timer.callback, None)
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
                self.catch_up_clock()
                self.run_due_timers()  # what the node does at a time comes before what it hears then
            try:
                return callback(*args)
            finally:
                if topic is not None and topic in self.handled:
                    self.handled[topic] += 1

        return counting

    def catch_up_clock(self) -> None:
        """Apply a /clock message that has arrived but not been handled yet.  The clock moves on
        only once every message sent so far has been handled, so a message can arrive together with
        the tick it was sent at; the executor, which took its ready work before that tick came,
        would otherwise handle the message at the time before (and the recorder stamp it so)."""
        for sub in list(self.node.subscriptions):
            if sub.topic_name != topics.CLOCK:
                continue
            try:
                while (taken := self._take(sub)) is not None:
                    sub.callback(taken)
            except Exception:  # noqa: BLE001 - a subscription destroyed meanwhile: nothing to apply
                continue

    @staticmethod
    def _take(sub: Any) -> Any:
        with sub.handle:
            taken = sub.handle.take_message(sub.msg_type, sub.raw)
        return None if taken is None else taken[0]

    def run_due_timers(self) -> None:
        """Fire every timer of the node that is due now, as the executor would.  A message sent at
        a tick can reach a node in the same executor turn as the tick itself; without this, the
        node would handle it before or after its own timers of that tick by chance."""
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
        """Run what is ready until nothing is, then report the counts and the time reached (only
        when they changed)."""
        idle = 0
        while idle < IDLE_SPINS:
            before = self.calls
            executor.spin_once(timeout_sec=0.0)
            self.run_due_timers()  # a timer the last tick made due, which the executor's wait missed
            idle = idle + 1 if self.calls == before else 0
        self.wrap()
        now = self.node.get_clock().now().nanoseconds
        state = (now, tuple(sorted(self.sent.items())), tuple(sorted(self.handled.items())))
        if state != self._last:
            self._last = state
            report = {"node": self.node.get_name(), "t": now, "sent": self.sent, "handled": self.handled}
            self.pub.publish(self._String(data=json.dumps(report)))


@dataclass
class LockstepLedger:
    """The latest report of each node, and whether the graph has done everything due at a time."""

    expected: list[str]
    reports: dict[str, dict] = field(default_factory=dict)

    def add(self, text: str) -> None:
        """One report (LOCKSTEP_ACK's JSON); a malformed one is ignored."""
        try:
            report = json.loads(text)
            name, t = str(report["node"]), int(report["t"])
            sent = {str(k): int(v) for k, v in report["sent"].items()}
            handled = {str(k): int(v) for k, v in report["handled"].items()}
        except (ValueError, KeyError, TypeError, AttributeError):
            return
        self.reports[name] = {"t": t, "sent": sent, "handled": handled}

    def waiting_for(self, t_ns: int) -> list[str]:
        """What keeps the graph from being done with time ``t_ns``: nodes that have not reached it,
        and topics with messages sent that a subscriber has not handled yet.  Empty: done."""
        waiting = [n for n in self.expected if n not in self.reports or self.reports[n]["t"] < t_ns]
        sent: dict[str, int] = {}
        for report in self.reports.values():
            for topic, n in report["sent"].items():
                sent[topic] = sent.get(topic, 0) + n
        for name, report in self.reports.items():
            for topic, n in report["handled"].items():
                if n < sent.get(topic, 0):
                    waiting.append(f"{name} on {topic} ({n} of {sent[topic]} handled)")
        return waiting
