"""The one ``main()`` of every rps node: init, spin, clean shutdown, parameter errors as exit 2.

Written the stock-Jazzy way (no ``with rclpy.init()``): try/finally and ``rclpy.try_shutdown``.
SIGINT and SIGTERM are handled here, not by rclpy: rclpy's handlers once in about ten stops
under load left a node idle in its executor's wait, SIGTERM received and nothing done, until
session.sh killed it 10 s later (a learner, and a recorder with its bag unclosed; py-spy showed
the main thread in ``Executor._wait_for_ready_callbacks``).  A Python handler only sets a flag;
the loop waits at most SPIN_TIMEOUT_S in rcl, then looks at it.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from typing import Any

from rps_common import lockstep
from rps_common.lockstep import LockstepAgent
from rps_common.ros_params import ParameterValueError
from rps_common.start_barrier import announce_clock_seen

CLEANUP_GRACE_S = 20.0  # s the node's own cleanup (bag closed, checkpoint written) may take; then
#   exit anyway, with code 1
TEARDOWN_GRACE_S = 3.0  # s the middleware's teardown may take after that cleanup; then exit with
#   code 0 (nothing is lost by then).  Under session.sh's 10 s before SIGKILL, so that a node
#   whose teardown hangs says so in its log and exits itself instead of being killed unnamed
SPIN_TIMEOUT_S = 0.1  # s the main loop waits for work before it looks for a stop signal again: the
#   longest a SIGINT or SIGTERM waits to be acted on (a wake-up costs some microseconds)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def spin_node(make_node: Callable[[], Any], args: list[str] | None = None, name: str = "node",
              until: Callable[[Any], bool] | None = None) -> int:  # fmt: skip
    """Create the node with ``make_node()`` and spin it until SIGINT or SIGTERM or shutdown, or
    until ``until(node)`` holds; returns the exit code."""
    import rclpy
    from rclpy._rclpy_pybind11 import RCLError
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in STOP_SIGNALS}
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = executor = None
    try:
        node = make_node()
        announce_clock_seen(node)
        agent = LockstepAgent(node) if lockstep.enabled() and node.get_parameter("use_sim_time").value else None
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok() and (until is None or not until(node)):
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
            if agent is not None:  # session.sh --lockstep: report once nothing is left to run
                agent.drain_and_report(executor)
    except ExternalShutdownException:  # the context was shut down from elsewhere
        pass
    except RCLError:
        # the context shut down while the executor was building its wait set: a normal stop.
        # Anything else is a real error.
        if rclpy.ok():
            raise
    except ParameterValueError as exc:
        print(f"{name}: {exc}", file=sys.stderr)
        return 2
    finally:
        # the node's own cleanup (bag closed, checkpoint written) runs first; if the middleware's
        # teardown then hangs (seen once under heavy load), a watchdog ends the process
        cleaned, done = threading.Event(), threading.Event()
        watchdog = threading.Thread(target=_watch_shutdown, args=(name, cleaned, done), daemon=True)
        watchdog.start()
        try:
            if executor is not None:
                _shut_executor(executor)
            if node is not None:
                node.destroy_node()
        finally:
            cleaned.set()
            try:
                rclpy.try_shutdown()
            finally:
                done.set()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return int(getattr(node, "exit_code", 0) or 0)  # a node that stopped itself says how


def _shut_executor(executor: Any) -> None:
    """Shut the executor down while its context lives.  Left to the garbage collector after
    ``rclpy.try_shutdown``, its ``__del__`` destroyed a guard condition whose handle was gone and
    printed a traceback into the node's log (once in a few hundred stops)."""
    from rclpy._rclpy_pybind11 import InvalidHandle, RCLError

    try:
        executor.shutdown(timeout_sec=1.0)
    except (InvalidHandle, RCLError):  # the context was shut down from elsewhere first
        pass


def _watch_shutdown(name: str, cleaned: threading.Event, done: threading.Event) -> None:
    """End the process if its cleanup takes over CLEANUP_GRACE_S (exit 1), or the teardown after
    it (``done`` not set) over TEARDOWN_GRACE_S (exit 0), saying which node and which stage."""
    if not cleaned.wait(CLEANUP_GRACE_S):
        print(f"{name}: its cleanup did not finish within {CLEANUP_GRACE_S:g} s; exiting", file=sys.stderr, flush=True)
        os._exit(1)
    if done.wait(TEARDOWN_GRACE_S):
        return  # shut down in time: the caller goes on
    print(f"{name}: the middleware's shutdown did not finish within {TEARDOWN_GRACE_S:g} s of the node's "
          "cleanup; exiting", file=sys.stderr, flush=True)  # fmt: skip
    os._exit(0)
