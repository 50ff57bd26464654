"""``ros2 launch rps_session live.launch.py``: a person plays, as ``ros2_ws/session.sh --live``.

The same nodes, executables and parameter files as the script's live session, on the wall clock:
the camera (``camera:=0``, a video or a folder of photos), the gesture node on hand landmarks,
the skin reader, the learner, the game driver, speech, the play page on ``port`` and the
recorder (the camera as JPEG, around the trials).  The launch ends after ``minutes``.  For the
play page's own webcam, use ``session.sh --live --camera browser``.
"""

from __future__ import annotations

import time

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from rps_session.launch_nodes import graph_nodes, in_session, recorder_and_monitor

NODES = (  # (name, package, executable): the script's --live nodes
    ("camera", "rps_perception", "camera"),
    ("gesture", "rps_perception", "gesture"),
    ("skin_reader", "rps_perception", "skin_reader"),
    ("learner", "rps_learner", "learner"),
    ("game_driver", "rps_motion", "game_driver"),
    ("speech", "rps_motion", "speech"),
    ("play", "rps_play", "play"),
)
SKIP_STREAM = "/icub/cam/left/image_raw"  # a live camera is recorded as JPEG


def generate_launch_description() -> LaunchDescription:
    wall = {"use_sim_time": False}
    extra = {
        "camera": {"source": LaunchConfiguration("camera")},
        "gesture": {"front_end": "landmarks", "debug_image": True, "fit_other_sizes": True},
        "learner": {"checkpoint_path": in_session("learner_state.npz")},
        "speech": {"mute": LaunchConfiguration("mute")},
        "play": {"port": LaunchConfiguration("port"), "session_dir": LaunchConfiguration("out"),
                 "browser_camera": False},
    }  # fmt: skip
    record, monitor = recorder_and_monitor(wall, SKIP_STREAM, [n for n, _, _ in NODES],
                                           {"record_camera": LaunchConfiguration("record_camera")})  # fmt: skip
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return LaunchDescription([
        DeclareLaunchArgument("camera", default_value="0", description="device index, video or photo folder"),
        DeclareLaunchArgument("port", default_value="8080", description="the play page's port"),
        DeclareLaunchArgument("minutes", default_value="20.0", description="minutes of play"),
        DeclareLaunchArgument("mute", default_value="false", description="true: no speech"),
        DeclareLaunchArgument("record_camera", default_value="trials", description="all, trials or none"),
        DeclareLaunchArgument("out", default_value=f"bags/{stamp}", description="session folder (must not exist)"),
        *graph_nodes(NODES, wall, extra), record, monitor,
        RegisterEventHandler(OnProcessExit(target_action=monitor, on_exit=[EmitEvent(event=Shutdown())])),
    ])  # fmt: skip
