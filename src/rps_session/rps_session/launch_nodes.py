"""The parts both launch files share (``launch/session.launch.py``, ``launch/live.launch.py``).

Only the launch files import this module: it needs ``launch`` and ``launch_ros``, which a
stock Jazzy install has and this project's venv does not.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from ament_index_python.packages import get_package_share_directory
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node
from rps_common.topics import CONTRACT


def config(package: str, name: str) -> list[str]:
    """The node's installed parameter file (``share/<pkg>/config/<name>.yaml``), where it has one."""
    path = os.path.join(get_package_share_directory(package), "config", f"{name}.yaml")
    return [path] if os.path.isfile(path) else []


def in_session(what: str) -> PythonExpression:
    """A path inside the session folder given as the ``out`` launch argument."""
    return PythonExpression(["'", LaunchConfiguration("out"), f"' + '/{what}'"])


def graph_nodes(nodes: Sequence[tuple[str, str, str]], clock: dict, extra: dict[str, dict]) -> list[Any]:
    """One ``Node`` per (name, package, executable), with its parameter file, the clock choice and
    its own values, in that order (later wins, as session.sh's ``-p`` after ``--params-file``)."""
    return [Node(package=pkg, executable=exe, name=name, output="screen",
                 parameters=[*config(pkg, name), clock, extra.get(name, {})]) for name, pkg, exe in nodes]  # fmt: skip


def recorder_and_monitor(clock: dict, skip_stream: str, wait_for: list[str], recorder: dict,
                         barrier: bool = False) -> tuple[Any, Any]:  # fmt: skip
    """The recorder (every contract topic but ``skip_stream``, the camera stream not recorded) and
    the monitor, which waits for ``wait_for`` (and, with ``barrier``, for each to see the held
    clock) and ends the session after the ``minutes`` argument."""
    record = Node(package="rps_session", executable="record", name="record", output="screen",
                  parameters=[clock, {"output": in_session("bag"), "topics": [t for t in CONTRACT if t != skip_stream],
                                      **recorder}])  # fmt: skip
    duration = PythonExpression(["float(", LaunchConfiguration("minutes"), ") * 60.0"])
    monitor = Node(package="rps_session", executable="monitor", name="monitor", output="screen",
                   parameters=[clock, {"duration": duration, "wait_for": [*wait_for, "record"],
                                       "clock_barrier": barrier}])  # fmt: skip
    return record, monitor
