"""``ros2 launch rps_session session.launch.py``: a simulated teaching session, as ``ros2_ws/session.sh``.

The same nodes, executables and parameter files (installed under ``share/<pkg>/config``) as the
script's default session, on simulated time.  The clock starts when the monitor has seen every
node and every recorder subscription ("all nodes up"), and the launch ends when the monitor
does, after ``minutes``.  session.sh stays the way where there is no ``ros2 launch``; it also
writes the summary and the report, which here are ``rps-session-summary`` and ``rps-report`` on
the bag afterwards.
"""

from __future__ import annotations

import os
import time

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.event_handlers import OnProcessExit, OnProcessIO
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

NODES = (  # (name, package, executable): the script's default --nodes
    ("game_driver", "rps_motion", "game_driver"),
    ("tutor", "rps_tutor_sim", "tutor"),
    ("gesture", "rps_perception", "gesture"),
    ("skin_reader", "rps_perception", "skin_reader"),
    ("learner", "rps_learner", "learner"),
)
NOT_RECORDED = "/icub/cam/left/image_raw/compressed"  # rendered frames are recorded raw


def config(package: str, name: str) -> str:
    """The node's installed parameter file."""
    return os.path.join(get_package_share_directory(package), "config", f"{name}.yaml")


def generate_launch_description() -> LaunchDescription:
    from rps_common.topics import CONTRACT

    out = LaunchConfiguration("out")
    seed = LaunchConfiguration("seed")
    sim = {"use_sim_time": True}
    extra = {"game_driver": {"seed": seed}, "tutor": {"seed": seed}, "gesture": {"front_end": "skin"},
             "learner": {"seed": seed, "checkpoint_path": PythonExpression(["'", out, "' + '/learner_state.npz'"])}}
    nodes = [Node(package=pkg, executable=exe, name=name, output="screen",
                  parameters=[config(pkg, name), sim, extra.get(name, {})]) for name, pkg, exe in NODES]
    record = Node(package="rps_session", executable="record", name="record", output="screen",
                  parameters=[sim, {"output": PythonExpression(["'", out, "' + '/bag'"]),
                                    "topics": [t for t in CONTRACT if t != NOT_RECORDED],
                                    "compression": LaunchConfiguration("compression")}])
    monitor = Node(package="rps_session", executable="monitor", name="monitor", output="screen",
                   parameters=[sim, {"duration": PythonExpression([LaunchConfiguration("minutes"), " * 60.0"]),
                                     "wait_for": [name for name, _, _ in NODES] + ["record"]}])
    clock = Node(package="rps_tutor_sim", executable="sim_clock", name="sim_clock",
                 parameters=[{"speedup": PythonExpression(["float(", LaunchConfiguration("speedup"), ")"])}])
    started = []

    def start_clock(event):  # once, when the monitor says every node is up
        if not started and b"all nodes up" in event.text:
            started.append(True)
            return [clock]
        return None

    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return LaunchDescription([
        DeclareLaunchArgument("minutes", default_value="20.0", description="simulated minutes"),
        DeclareLaunchArgument("speedup", default_value="10.0", description="simulated seconds per wall second"),
        DeclareLaunchArgument("seed", default_value="0", description="seed of every node"),
        DeclareLaunchArgument("out", default_value=f"bags/{stamp}", description="session folder (must not exist)"),
        DeclareLaunchArgument("compression", default_value="zstd", description="bag chunks: zstd, lz4 or none"),
        *nodes, record, monitor,
        RegisterEventHandler(OnProcessIO(target_action=monitor, on_stdout=start_clock)),
        RegisterEventHandler(OnProcessExit(target_action=monitor, on_exit=[EmitEvent(event=Shutdown())])),
    ])  # fmt: skip
