"""``ros2 launch rps_session live.launch.py``: a person plays, as ``ros2_ws/session.sh --live``.

The same nodes, executables and parameter files as the script's live session, on the wall clock:
the camera (``camera:=0``, a video, a folder of photos; ``camera:=browser`` for the play page's
webcam), the gesture node on hand landmarks, the skin reader, the learner, the game driver,
speech, the play page on ``port`` and the recorder (the camera as JPEG, around the trials).  The
launch ends after ``minutes``.
"""

from __future__ import annotations

import os
import time

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.conditions import UnlessCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

NODES = (  # (name, package, executable): the script's --live nodes
    ("camera", "rps_perception", "camera"),
    ("gesture", "rps_perception", "gesture"),
    ("skin_reader", "rps_perception", "skin_reader"),
    ("learner", "rps_learner", "learner"),
    ("game_driver", "rps_motion", "game_driver"),
    ("speech", "rps_motion", "speech"),
    ("play", "rps_play", "play"),
)
NOT_RECORDED = "/icub/cam/left/image_raw"  # a live camera is recorded as JPEG


def config(package: str, name: str) -> list[str]:
    """The node's installed parameter file, where it has one."""
    path = os.path.join(get_package_share_directory(package), "config", f"{name}.yaml")
    return [path] if os.path.isfile(path) else []


def generate_launch_description() -> LaunchDescription:
    from rps_common.topics import CONTRACT

    out, camera = LaunchConfiguration("out"), LaunchConfiguration("camera")
    browser = PythonExpression(["'", camera, "' == 'browser'"])
    wall = {"use_sim_time": False}
    extra = {
        "camera": {"source": camera},
        "gesture": {"front_end": "landmarks", "debug_image": True, "fit_other_sizes": True},
        "learner": {"checkpoint_path": PythonExpression(["'", out, "' + '/learner_state.npz'"])},
        "speech": {"mute": LaunchConfiguration("mute")},
        "play": {"port": LaunchConfiguration("port"), "session_dir": out, "browser_camera": browser},
    }
    nodes = [Node(package=pkg, executable=exe, name=name, output="screen",
                  parameters=[*config(pkg, name), wall, extra.get(name, {})],
                  condition=UnlessCondition(browser) if name == "camera" else None)
             for name, pkg, exe in NODES]
    record = Node(package="rps_session", executable="record", name="record", output="screen",
                  parameters=[wall, {"output": PythonExpression(["'", out, "' + '/bag'"]),
                                     "topics": [t for t in CONTRACT if t != NOT_RECORDED],
                                     "record_camera": LaunchConfiguration("record_camera")}])
    monitor = Node(package="rps_session", executable="monitor", name="monitor", output="screen",
                   parameters=[wall, {"duration": PythonExpression([LaunchConfiguration("minutes"), " * 60.0"]),
                                      "wait_for": [name for name, _, _ in NODES if name != "camera"] + ["record"]}])
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return LaunchDescription([
        DeclareLaunchArgument("camera", default_value="0", description="device index, video, photo folder, or browser"),
        DeclareLaunchArgument("port", default_value="8080", description="the play page's port"),
        DeclareLaunchArgument("minutes", default_value="20.0", description="minutes of play"),
        DeclareLaunchArgument("mute", default_value="false", description="true: no speech"),
        DeclareLaunchArgument("record_camera", default_value="trials", description="all, trials or none"),
        DeclareLaunchArgument("out", default_value=f"bags/{stamp}", description="session folder (must not exist)"),
        *nodes, record, monitor,
        RegisterEventHandler(OnProcessExit(target_action=monitor, on_exit=[EmitEvent(event=Shutdown())])),
    ])  # fmt: skip
