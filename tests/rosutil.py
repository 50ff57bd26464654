"""Helpers for in-process node tests: a private context, an executor, spinning until a condition."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor


@contextmanager
def ros_context() -> Iterator[tuple[Context, SingleThreadedExecutor]]:
    """A fresh rclpy context and an executor on it; shut down afterwards (stock-Jazzy style)."""
    ctx = Context()
    rclpy.init(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    try:
        yield ctx, ex
    finally:
        ex.shutdown()
        rclpy.try_shutdown(context=ctx)


def spin_until(ex: SingleThreadedExecutor, cond: Callable[[], bool], timeout: float = 10.0, step: float = 0.02) -> bool:
    """Spin ``ex`` until ``cond()`` holds or ``timeout`` seconds pass; returns ``cond()``."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        ex.spin_once(timeout_sec=step)
    return cond()


def publisher_to(ctx, ex: SingleThreadedExecutor, node, msg_class, topic: str):
    """Add ``node`` and a helper node to ``ex``; return (helper, publisher on ``topic``) once the
    publisher has matched a subscriber (the contract's QoS)."""
    from rclpy.node import Node

    from rps_common import topics

    helper = Node("helper", context=ctx)
    pub = helper.create_publisher(msg_class, topic, topics.qos_profile(topic))
    ex.add_node(node)
    ex.add_node(helper)
    assert spin_until(ex, lambda: pub.get_subscription_count() > 0), f"no subscriber matched {topic}"
    return helper, pub


class LockStepClock:
    """Drives ``/clock`` from the test: every node with use_sim_time sees time advance only
    when the test says, and the executor handles everything due before time moves on."""

    def __init__(self, ctx, ex, start: float = 1.0) -> None:
        from rclpy.node import Node
        from rosgraph_msgs.msg import Clock

        from rps_common import topics

        self._Clock = Clock
        self._stamp = topics.seconds_to_stamp
        self.node = Node("lockstep_clock", context=ctx)
        self.pub = self.node.create_publisher(Clock, topics.CLOCK, topics.qos_profile(topics.CLOCK))
        self.ex = ex
        self.t = start
        ex.add_node(self.node)

    def publish(self) -> None:
        msg = self._Clock()
        msg.clock.sec, msg.clock.nanosec = self._stamp(self.t)
        self.pub.publish(msg)

    def advance(self, seconds: float, step: float = 0.02, spins: int = 6) -> None:
        """Move time on by ``seconds`` in steps of ``step``, spinning after each."""
        n = int(round(seconds / step))
        for _ in range(n):
            self.t += step
            self.publish()
            for _ in range(spins):
                self.ex.spin_once(timeout_sec=0.0)
