"""Log lines that carry the session's time.

rcutils stamps every log line with the wall clock; on a simulated session at 10x that says
nothing about when in the session something happened.  :func:`session_info` prefixes the node's
ROS time (sim time under ``use_sim_time``) so a log can be read beside the bag.
"""

from __future__ import annotations

from typing import Any


def session_stamp(node: Any) -> str:
    """``[t=123.40 s]`` of the node's clock when it runs on sim time, else the empty string."""
    if not node.get_parameter("use_sim_time").value:
        return ""
    return f"[t={node.get_clock().now().nanoseconds * 1e-9:.2f} s] "


def session_info(node: Any, text: str) -> None:
    """Log ``text`` at INFO, stamped with the session's time (see the module docstring)."""
    node.get_logger().info(session_stamp(node) + text)
