"""The one ``main()`` of every rps node: init, spin, clean shutdown, parameter errors as exit 2.

Written the stock-Jazzy way (no ``with rclpy.init()``): try/finally and ``rclpy.try_shutdown``.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable
from typing import Any

from rps_interfaces.ros_params import ParameterValueError

SHUTDOWN_GRACE_S = 20.0  # s the DDS teardown may take after the node's own cleanup; then exit anyway


def spin_node(make_node: Callable[[], Any], args: list[str] | None = None, name: str = "node",
              until: Callable[[Any], bool] | None = None) -> int:  # fmt: skip
    """Create the node with ``make_node()`` and spin it until Ctrl-C or shutdown, or until
    ``until(node)`` holds; returns the exit code."""
    import rclpy
    from rclpy._rclpy_pybind11 import RCLError
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        if until is None:
            rclpy.spin(node)
        else:
            while rclpy.ok() and not until(node):
                rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        # SIGTERM/SIGINT shut the context down while the executor was building its wait set:
        # that is a normal stop.  Anything else is a real error.
        if rclpy.ok():
            raise
    except ParameterValueError as exc:
        print(f"{name}: {exc}", file=sys.stderr)
        return 2
    finally:
        # the node's own cleanup (bag closed, checkpoint written) runs first; if the middleware's
        # teardown then hangs (seen once under heavy load), a watchdog ends the process
        cleaned = threading.Event()
        watchdog = threading.Timer(SHUTDOWN_GRACE_S, _force_exit, args=(name, cleaned))
        watchdog.daemon = True
        watchdog.start()
        if node is not None:
            node.destroy_node()
        cleaned.set()
        rclpy.try_shutdown()
    return 0


def _force_exit(name: str, cleaned: threading.Event) -> None:
    print(f"{name}: shutdown did not finish within {SHUTDOWN_GRACE_S:g} s; exiting", file=sys.stderr, flush=True)
    os._exit(0 if cleaned.is_set() else 1)
