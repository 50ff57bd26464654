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
