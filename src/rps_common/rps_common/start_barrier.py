"""The session's start barrier: the simulated clock runs only once every node has seen it.

A node on simulated time reads 0 until its first ``/clock`` message. If the game began while one
node (the recorder, say) had not yet matched ``/clock``, that node would stamp or time its first
messages at 0. So the session clock starts held at its first tick; each node announces on
``/rps/session/clock_seen`` once its own clock reads that tick; the monitor, having heard every
node, publishes ``/rps/session/start``; and only then does the clock run.

Every node started through :func:`rps_common.node_main.spin_node` announces itself
(:func:`announce_clock_seen`); the monitor and the sim clock hold the other two ends.
"""

from __future__ import annotations

from typing import Any

from rps_common import topics

POLL_S = 0.05  # wall s between a node's looks at its clock before it has seen one
REPEAT_S = 1.0  # wall s between repeats of a barrier message until the other side has acted on it:
#   latched (transient-local) delivery alone once left a session held for minutes under load


def announce_clock_seen(node: Any) -> None:
    """If ``node`` runs on simulated time, publish its name on SESSION_CLOCK_SEEN as soon as its
    clock reads a time above 0, and again every REPEAT_S until the session starts."""
    from rclpy.clock import Clock, ClockType
    from std_msgs.msg import String

    if not node.get_parameter("use_sim_time").value:
        return
    latched = topics.qos_profile(topics.BARRIER_QOS)
    pub = node.create_publisher(String, topics.SESSION_CLOCK_SEEN, latched)
    state = {"seen_at": None, "started": False, "last": 0.0}
    steady = Clock(clock_type=ClockType.STEADY_TIME)

    def started(_msg: String) -> None:
        state["started"] = True

    node.create_subscription(String, topics.SESSION_START, started, latched)

    def look() -> None:
        if state["started"]:
            timer.cancel()
            return
        now = node.get_clock().now().nanoseconds
        wall = steady.now().nanoseconds * 1e-9
        if now > 0 and (state["seen_at"] is None or wall - state["last"] >= REPEAT_S):
            if state["seen_at"] is None:
                state["seen_at"] = now
                node.get_logger().info(f"clock seen at t = {now * 1e-9:.3f} s")
            pub.publish(String(data=node.get_name()))
            state["last"] = wall

    timer = node.create_timer(POLL_S, look, clock=steady)


class ClockSeenLog:
    """Which nodes have announced that their clock runs (the monitor's end of the barrier)."""

    def __init__(self, expected: list[str]) -> None:
        self.expected = [n for n in expected if n]
        self.seen: set[str] = set()

    def heard(self, name: str) -> None:
        """A node announced itself."""
        self.seen.add(name)

    @property
    def missing(self) -> list[str]:
        """Expected nodes not heard from yet, in the order expected."""
        return [n for n in self.expected if n not in self.seen]
