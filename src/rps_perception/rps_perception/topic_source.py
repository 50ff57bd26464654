"""Frames for ``rps-collect-gestures`` from a ROS image topic: the iCub's eye camera on the robot.

On the robot the eye camera is a topic (``/icub/cam/left/image_raw``), not a device, so the
preliminary teaching phase reads it there: ``rps-collect-gestures --source topic`` (or
``topic:/other/image``).  :class:`TopicSource` has the live sources' ``read``: the next frame the
topic gave (in order: the subscription keeps the last 5), or None after READ_TIMEOUT_S without
one.  A frame that is not a colour image, or whose data does not match its header, is dropped
with a rate-limited warning that says what was wrong, and counted (``dropped``); it never ends
the take.
"""

from __future__ import annotations

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rps_common.images import colour_frame
from sensor_msgs.msg import Image

from rps_common import topics
from rps_perception.dataset import fit_to_camera

READ_TIMEOUT_S = 0.05  # a read waits this long for a frame (collect.MAX_EMPTY_READS of them,
#   15 s, end a take whose camera stopped)
WARN_EVERY_S = 5.0  # a dropped frame's warning is repeated at most this often


class TopicSource:
    """The frames of an image topic (sensor-data QoS), one a read, fitted to 320x240."""

    is_device = True  # a live source: a take labels it by prompting, not by time

    def __init__(self, topic: str = topics.CAMERA_LEFT, context: Context | None = None,
                 ros_args: list[str] | None = None) -> None:  # fmt: skip
        self._own_context = context is None
        if context is None:
            context = Context()
            rclpy.init(args=ros_args, context=context)
        self._context = context
        self.node = rclpy.create_node("rps_collect_gestures", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.node.create_subscription(Image, topic, self._on_image, topics.qos_profile(topics.SENSOR_DATA))
        self.description = f"topic {topic}"
        self.finished = False  # a topic does not end
        self.frames = 0  # frames given by read
        self.dropped = 0  # frames that could not be read as a colour image
        self._latest = None

    def _on_image(self, msg: Image) -> None:
        try:
            self._latest = fit_to_camera(colour_frame(msg))
        except Exception as exc:  # noqa: BLE001 - a bad frame is dropped, never fatal
            self.dropped += 1
            self.node.get_logger().warning(f"dropped a frame of {self.description}: {exc}",
                                           throttle_duration_sec=WARN_EVERY_S)  # fmt: skip

    def read(self):
        """The next frame that came, or None when none came within READ_TIMEOUT_S."""
        self._latest = None
        self.executor.spin_once(timeout_sec=READ_TIMEOUT_S)
        frame, self._latest = self._latest, None
        if frame is not None:
            self.frames += 1
        return frame

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()
        if self._own_context:
            rclpy.try_shutdown(context=self._context)
