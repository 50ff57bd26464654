"""``ros2 launch rps_session session.launch.py``: a simulated teaching session, as ``ros2_ws/session.sh``.

The same nodes, executables and parameter files (installed under ``share/<pkg>/config``) as the
script's default session, on simulated time.  The clock starts held and runs once every node
has seen it and the recorder subscribes (the monitor's start barrier, rps_common.start_barrier),
and the launch ends when the monitor does, after ``minutes``.  session.sh stays the way where
there is no ``ros2 launch``; it also writes the summary and the report, which here are
``rps-session-summary`` and ``rps-report`` on the bag afterwards.
"""

from __future__ import annotations

import time

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node
from rps_session.launch_nodes import graph_nodes, in_session, recorder_and_monitor

NODES = (  # (name, package, executable): the script's default --nodes
    ("game_driver", "rps_motion", "game_driver"),
    ("tutor", "rps_tutor_sim", "tutor"),
    ("gesture", "rps_perception", "gesture"),
    ("skin_reader", "rps_perception", "skin_reader"),
    ("learner", "rps_learner", "learner"),
)
SKIP_STREAM = "/icub/cam/left/image_raw/compressed"  # rendered frames are recorded raw


def generate_launch_description() -> LaunchDescription:
    seed = LaunchConfiguration("seed")
    sim = {"use_sim_time": True}
    extra = {"game_driver": {"seed": seed}, "tutor": {"seed": seed}, "gesture": {"front_end": "skin"},
             "learner": {"seed": seed, "checkpoint_path": in_session("learner_state.npz")}}  # fmt: skip
    recorder = {"compression": LaunchConfiguration("compression")}
    record, monitor = recorder_and_monitor(sim, SKIP_STREAM, [n for n, _, _ in NODES], recorder, barrier=True)
    speedup = PythonExpression(["float(", LaunchConfiguration("speedup"), ")"])
    clock = Node(package="rps_tutor_sim", executable="sim_clock", name="sim_clock",
                 parameters=[{"speedup": speedup, "hold": True}])  # fmt: skip

    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return LaunchDescription([
        DeclareLaunchArgument("minutes", default_value="20.0", description="simulated minutes"),
        DeclareLaunchArgument("speedup", default_value="10.0", description="simulated seconds per wall second"),
        DeclareLaunchArgument("seed", default_value="0", description="seed of every node"),
        DeclareLaunchArgument("out", default_value=f"bags/{stamp}", description="session folder (must not exist)"),
        DeclareLaunchArgument("compression", default_value="zstd", description="bag chunks: zstd, lz4 or none"),
        *graph_nodes(NODES, sim, extra), record, monitor, clock,
        RegisterEventHandler(OnProcessExit(target_action=monitor, on_exit=[EmitEvent(event=Shutdown())])),
    ])  # fmt: skip
