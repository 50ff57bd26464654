"""``ros2 run rps_tutor_sim tutor``: the simulated person in front of the robot.

Hears ``/iSpeak``; at "go" shows a random move to the camera (rendered frames on
``/icub/cam/left/image_raw``, ``camera_rate`` Hz while the hand is up, ``idle_rate`` Hz of the
empty scene otherwise); sees the robot's move from the hand joints in ``/joint_states``; judges
the spoken answer by the rules; after the feedback delay presses the left (right answer) or the
right (wrong answer) forearm (``/icub/skin/*_forearm_comp`` at 50 Hz while touched).  Its
unreliability is set by parameters; the defaults are the paper's simulation.  For evaluation it
publishes the ground truth the robot never sees: the move it shows, at "go"
(``/tutor_sim/shown_move``), and each judgement as JSON (``/tutor_sim/judgement``), and logs both.
"""

from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node
from rps_common.images import fill_image
from rps_common.node_health import InputHealth
from rps_common.node_log import session_info
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare
from rps_common.vocabulary import Move
from rps_motion.choreography import RIGHT_ARM_JOINTS, move_from_hand
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32MultiArray, String

from rps_common import topics
from rps_tutor_sim.tutor_core import Judgement, SimulatedTutor, TutorTiming
from rps_tutor_sim.tutor_policy import TUTOR_RANGES, TutorPolicy

SKIN_RATE = topics.SKIN_RATE_HZ
MAX_SKIN_CATCH_UP = 50  # samples published at most per tick (1 s) after a jump of sim time


class TutorNode(Node):
    """Thin ROS shell around :class:`SimulatedTutor`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("tutor", **kwargs)
        d = TutorPolicy()
        about = {"delay_min": "s, shortest feedback delay", "delay_max": "s, longest feedback delay",
                 "p_missing": "probability of giving no feedback", "p_wrong": "probability of a wrong sign",
                 "intensity_spread": "|r| in [1-s, 1+s]", "habituation_tau": "s, reward decay (0: none)"}  # fmt: skip
        policy = TutorPolicy(**{name: declare(self, name, getattr(d, name), about[name], lo=lo, hi=hi)
                                for name, (lo, hi) in TUTOR_RANGES.items()})  # fmt: skip
        seed = declare(self, "seed", 0, "seed of the tutor's moves, scenes and feedback", lo=0, hi=2**31 - 1)
        self.camera_rate = declare(
            self, "camera_rate", 15.0, "Hz of camera frames while the hand is shown", lo=1.0, hi=60.0
        )
        idle_rate = declare(self, "idle_rate", 2.0, "Hz of camera frames of the empty scene", lo=0.5, hi=60.0)
        try:
            self.tutor = SimulatedTutor(policy, seed, TutorTiming())
        except ValueError as exc:
            raise ParameterValueError(f"node 'tutor': {exc}") from None
        self.health = InputHealth(self, "rps_tutor_sim/tutor", "simulated_person")
        self.counts = self.health.counts
        qos = topics.qos_profile
        self.pub_cam = self.create_publisher(Image, topics.CAMERA_LEFT, qos(topics.CAMERA_LEFT))
        self.pub_skin = {
            "left": self.create_publisher(Float32MultiArray, topics.SKIN_LEFT_FOREARM, qos(topics.SKIN_LEFT_FOREARM)),
            "right": self.create_publisher(
                Float32MultiArray, topics.SKIN_RIGHT_FOREARM, qos(topics.SKIN_RIGHT_FOREARM)
            ),
        }
        self.pub_shown = self.create_publisher(String, topics.TUTOR_SIM_SHOWN_MOVE, qos(topics.TUTOR_SIM_SHOWN_MOVE))
        self.pub_judgement = self.create_publisher(String, topics.TUTOR_SIM_JUDGEMENT, qos(topics.TUTOR_SIM_JUDGEMENT))
        self.create_subscription(String, topics.SPEECH, self.on_speech, qos(topics.SPEECH))
        self.create_subscription(JointState, topics.JOINT_STATES, self.on_joints, qos(topics.JOINT_STATES))
        self.create_timer(1.0 / self.camera_rate, self.on_camera)
        self.create_timer(1.0 / SKIN_RATE, self.on_skin)
        self._idle_every = max(1, round(self.camera_rate / idle_rate))
        self._ticks = 0
        self._after_go = False
        self._last_skin: float | None = None

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_speech(self, msg: String) -> None:
        event = self.tutor.hear(msg.data, self.now())
        if isinstance(event, Move):
            self.pub_shown.publish(String(data=event.word))
            session_info(self, f"shows {event.word}")
        elif isinstance(event, Judgement):
            self.pub_judgement.publish(String(data=event.to_json()))
            session_info(self, event.describe())
        if msg.data.strip().lower() == "go":
            self._after_go = True
        elif self.tutor.judged and self._after_go:
            self._after_go = False
            self.counts["judged"] += 1

    def on_joints(self, msg: JointState) -> None:
        if list(msg.name) != list(RIGHT_ARM_JOINTS) or len(msg.position) != len(RIGHT_ARM_JOINTS):
            self.health.reject(
                "bad_joint_state", f"dropped /joint_states: {len(msg.position)} positions of {list(msg.name)[:3]}..."
            )
            return
        if not np.all(np.isfinite(msg.position)):
            self.health.reject("bad_joint_state", "dropped /joint_states: positions contain NaN or Inf")
            return
        if not self._after_go:
            return
        self.tutor.see_robot_hand(move_from_hand(msg.position))

    def on_camera(self) -> None:
        t = self.now()
        self._ticks += 1
        if self.tutor.showing(t) or self._ticks % self._idle_every == 0:
            img = fill_image(Image(), self.tutor.frame(t))
            img.header.stamp = self.get_clock().now().to_msg()
            img.header.frame_id = "icub_left_eye"
            self.pub_cam.publish(img)

    def on_skin(self) -> None:
        """Publish the 50 Hz skin samples due since the last tick (several when sim time steps coarsely)."""
        now = self.now()
        if self._last_skin is None or now < self._last_skin:
            self._last_skin = now - 1.0 / SKIN_RATE
        n = min(int((now - self._last_skin) * SKIN_RATE + 1e-6), MAX_SKIN_CATCH_UP)
        for k in range(n):
            t = self._last_skin + (k + 1) / SKIN_RATE
            for side, values in self.tutor.skin(t):
                self.pub_skin[side].publish(Float32MultiArray(data=values.tolist()))
        self._last_skin += n / SKIN_RATE if n < MAX_SKIN_CATCH_UP else now - self._last_skin


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_tutor_sim tutor``."""
    return spin_node(TutorNode, args, "tutor")


if __name__ == "__main__":
    sys.exit(main())
