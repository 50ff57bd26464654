"""The topic contract of DESIGN.md: names, message types and QoS of every topic.

Every node imports its names from here.  Message types are given as ``pkg/msg/Type`` strings
(what rosbags and ``ros2 topic`` use); :func:`message_class` imports the rclpy class lazily,
so this module itself needs no ROS installation.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

# a forearm skin port: 384 values (32 triangles x 12; 240 real taxels), 0..255, 50 Hz while touched
SKIN_TAXEL_VALUES = 384
SKIN_RATE_HZ = 50.0
SKIN_CONTACT_THRESHOLD = 10.0  # taxel value (0..255) below which a taxel counts as untouched (the
#   compensated skin reads a few units of noise at rest): the skin reader's default, and the touch tables'

# camera, skin, speech, face, arm (the iCub's YARP ports)
CAMERA_LEFT = "/icub/cam/left/image_raw"
CAMERA_LEFT_COMPRESSED = CAMERA_LEFT + "/compressed"  # image_transport's name for its JPEG stream
CAMERA_STREAMS = (CAMERA_LEFT, CAMERA_LEFT_COMPRESSED)  # the eye's two streams: a session records one
SKIN_LEFT_FOREARM = "/icub/skin/left_forearm_comp"
SKIN_RIGHT_FOREARM = "/icub/skin/right_forearm_comp"
SPEECH = "/iSpeak"
FACE = "/icub/face/emotions/in"
RIGHT_ARM_COMMAND = "/icub/right_arm/command"
JOINT_STATES = "/joint_states"
# the game
ROBOT_MOVE = "/rps/robot_move"
TUTOR_MOVE = "/rps/tutor_move"
ANSWER = "/rps/answer"
REWARD = "/rps/reward"
# the learner's state, for bags and reports
LEARNER_PATHWAYS = "/rps/learner/pathways"
LEARNER_OUTPUT_ACTIVITY = "/rps/learner/output_activity"
LEARNER_MODULATION = "/rps/learner/modulation"
LEARNER_THRESHOLDS = "/rps/learner/thresholds"
# the simulated tutor's ground truth, for evaluation only (no node of the robot reads them): the move
# it showed, at "go", and each judgement as JSON (rps_tutor_sim.tutor_core.Judgement)
TUTOR_SIM_SHOWN_MOVE = "/tutor_sim/shown_move"
TUTOR_SIM_JUDGEMENT = "/tutor_sim/judgement"
# rejected-input counters of every node (diagnostic_msgs/DiagnosticArray)
DIAGNOSTICS = "/diagnostics"
CLOCK = "/clock"

# the session's start barrier (rps_common.start_barrier), not part of the recorded contract:
SESSION_CLOCK_SEEN = "/rps/session/clock_seen"  # std_msgs/String: a node's name, once its clock runs
SESSION_START = "/rps/session/start"  # std_msgs/String: sent once every node has seen the clock


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile described without rclpy: ``reliable`` or best effort, keep-last ``depth``."""

    reliable: bool = True
    depth: int = 10
    transient_local: bool = False


SENSOR_DATA = QosSpec(reliable=False, depth=5)  # rclpy's qos_profile_sensor_data
SKIN = QosSpec(reliable=True, depth=1000)  # a touch is the reward: none of its 50 Hz samples may be
#   lost (best effort lost some at 10x, and a replay then gave other rewards than the session);
#   1000 deep (20 s of samples): with 50, a recorder busy writing camera frames lost ~6 % in bursts
REWARD_QOS = SKIN  # rewards come one per touched skin sample, at the same 50 Hz: with depth 20 a
#   recorder (or learner) busy for 0.4 s lost some under load, and the bag then held fewer
#   rewards than the learner was given (tests/session/test_rerun_on_bag.py, 2 of 3 runs beside a CPU hog)
EVENTS = QosSpec(reliable=True, depth=20)  # game events: none may be lost
STATE = QosSpec(reliable=True, depth=10)
CLOCK_QOS = QosSpec(reliable=False, depth=1)  # as ROS publishes /clock
BARRIER_QOS = QosSpec(reliable=True, depth=1, transient_local=True)  # latched: a late subscriber
#   still hears each node's one message

# topic -> (message type, QoS)
CONTRACT: dict[str, tuple[str, QosSpec]] = {
    CAMERA_LEFT: ("sensor_msgs/msg/Image", SENSOR_DATA),
    CAMERA_LEFT_COMPRESSED: ("sensor_msgs/msg/CompressedImage", SENSOR_DATA),
    SKIN_LEFT_FOREARM: ("std_msgs/msg/Float32MultiArray", SKIN),
    SKIN_RIGHT_FOREARM: ("std_msgs/msg/Float32MultiArray", SKIN),
    SPEECH: ("std_msgs/msg/String", EVENTS),
    FACE: ("std_msgs/msg/String", EVENTS),
    RIGHT_ARM_COMMAND: ("trajectory_msgs/msg/JointTrajectory", EVENTS),
    JOINT_STATES: ("sensor_msgs/msg/JointState", SENSOR_DATA),
    ROBOT_MOVE: ("std_msgs/msg/String", EVENTS),
    TUTOR_MOVE: ("std_msgs/msg/String", EVENTS),
    ANSWER: ("std_msgs/msg/String", EVENTS),
    REWARD: ("std_msgs/msg/Float32", REWARD_QOS),
    LEARNER_PATHWAYS: ("std_msgs/msg/Float32MultiArray", STATE),
    LEARNER_OUTPUT_ACTIVITY: ("std_msgs/msg/Float32MultiArray", STATE),
    LEARNER_MODULATION: ("std_msgs/msg/Float32", STATE),
    LEARNER_THRESHOLDS: ("std_msgs/msg/Float32MultiArray", STATE),
    TUTOR_SIM_SHOWN_MOVE: ("std_msgs/msg/String", EVENTS),
    TUTOR_SIM_JUDGEMENT: ("std_msgs/msg/String", EVENTS),
    DIAGNOSTICS: ("diagnostic_msgs/msg/DiagnosticArray", STATE),
    CLOCK: ("rosgraph_msgs/msg/Clock", CLOCK_QOS),
}

# topic -> the node of the simulated graph that publishes it (/diagnostics and /clock have many or
# none): where session.sh --fault puts a lossy link, by remapping this node's publisher
PUBLISHER: dict[str, str] = {
    CAMERA_LEFT: "tutor", SKIN_LEFT_FOREARM: "tutor", SKIN_RIGHT_FOREARM: "tutor",
    SPEECH: "game_driver", FACE: "game_driver", RIGHT_ARM_COMMAND: "game_driver", JOINT_STATES: "game_driver",
    ROBOT_MOVE: "game_driver", TUTOR_MOVE: "gesture", ANSWER: "learner", REWARD: "skin_reader",
    LEARNER_PATHWAYS: "learner", LEARNER_OUTPUT_ACTIVITY: "learner", LEARNER_MODULATION: "learner",
    LEARNER_THRESHOLDS: "learner", TUTOR_SIM_SHOWN_MOVE: "tutor", TUTOR_SIM_JUDGEMENT: "tutor",
}  # fmt: skip


def seconds_to_stamp(t: float) -> tuple[int, int]:
    """(sec, nanosec) of a time in seconds, rounded to the nanosecond (for /clock and stamps)."""
    sec, nanosec = divmod(round(t * 1e9), 1_000_000_000)
    return int(sec), int(nanosec)


def message_type(topic: str) -> str:
    """The ``pkg/msg/Type`` of a contract topic; ``KeyError`` names an unknown topic."""
    try:
        return CONTRACT[topic][0]
    except KeyError:
        raise KeyError(f"{topic!r} is not a contract topic (see rps_common.topics.CONTRACT)") from None


def message_class(topic_or_type: str) -> Any:
    """Import the rclpy message class of a topic or of a ``pkg/msg/Type`` string."""
    name = topic_or_type if "/msg/" in topic_or_type else message_type(topic_or_type)
    pkg, _, cls = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), cls)


def qos_profile(topic_or_spec: str | QosSpec) -> Any:
    """The rclpy ``QoSProfile`` of a contract topic (or of a :class:`QosSpec`)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    spec = topic_or_spec if isinstance(topic_or_spec, QosSpec) else CONTRACT[topic_or_spec][1]
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=spec.depth,
        reliability=ReliabilityPolicy.RELIABLE if spec.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local else DurabilityPolicy.VOLATILE,
    )
