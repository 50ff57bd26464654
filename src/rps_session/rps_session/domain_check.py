"""Whether a ROS domain already holds a graph (session.sh asks before it starts one there).

Two sessions on one domain hear each other's moves, answers and clocks: their bags merge into
nonsense with no error. A session therefore refuses a domain in which discovery finds any node,
unless it is told to join (``session.sh --join``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

DISCOVERY_S = 5.0  # wall s to listen at most (it stops at the first node found): under load,
#   localhost discovery took over 2 s to show a node that was there
FOUND_GRACE_S = 0.5  # wall s listened after the first node is found, for the others of its graph


def nodes_on_domain(wait_s: float = DISCOVERY_S) -> list[str]:
    """The fully qualified names of the nodes discovery finds on this process's ROS domain."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        probe = rclpy.create_node("rps_domain_probe", context=context, start_parameter_services=False)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(probe)
        end = time.monotonic() + wait_s
        names: list[str] = []
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
            found = sorted(f"{ns.rstrip('/')}/{name}" for name, ns in probe.get_node_names_and_namespaces()
                           if name != "rps_domain_probe")  # fmt: skip
            if found and not names:  # a graph is there: a moment more to see the rest of it
                end = min(end, time.monotonic() + FOUND_GRACE_S)
            names = found
        executor.shutdown()
        probe.destroy_node()
        return names
    finally:
        rclpy.try_shutdown(context=context)


def main(argv: list[str] | None = None) -> int:
    """``python -m rps_session.domain_check``: exit 2 with one line naming the domain and its
    nodes when discovery finds any."""
    argparse.ArgumentParser(prog="rps_session.domain_check", description=__doc__).parse_args(argv)
    found = nodes_on_domain()
    if found:
        shown = ", ".join(found[:8]) + (f" and {len(found) - 8} more" if len(found) > 8 else "")
        print(f"session.sh: ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')} already has nodes: {shown}. "
              "Another session (or another graph) runs there: unset ROS_DOMAIN_ID to get a free domain, "
              "choose another, or pass --join to share it", file=sys.stderr)  # fmt: skip
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
