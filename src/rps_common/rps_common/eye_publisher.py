"""The eye camera's two streams, as image_transport offers them: raw, and JPEG on ``.../compressed``.

The JPEG is made only while someone subscribes to it (the recorder of a live session), so a
camera costs its encoding only when frames are recorded.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rps_common import topics
from rps_common.images import fill_compressed, fill_image


class EyePublisher:
    """Publishes rgb frames on ``/icub/cam/left/image_raw`` and its ``/compressed`` stream."""

    def __init__(self, node: Any, frame_id: str = "icub_left_eye") -> None:
        from sensor_msgs.msg import CompressedImage, Image

        self._node, self.frame_id = node, frame_id
        self._image, self._compressed = Image, CompressedImage
        qos = topics.qos_profile
        self.raw = node.create_publisher(Image, topics.CAMERA_LEFT, qos(topics.CAMERA_LEFT))
        self.compressed = node.create_publisher(
            CompressedImage, topics.CAMERA_LEFT_COMPRESSED, qos(topics.CAMERA_LEFT_COMPRESSED)
        )

    def publish(self, rgb: np.ndarray) -> None:
        """One frame, stamped now, on the raw stream and (if it has subscribers) the compressed one."""
        stamp = self._node.get_clock().now().to_msg()
        msg = fill_image(self._image(), rgb)
        msg.header.stamp, msg.header.frame_id = stamp, self.frame_id
        self.raw.publish(msg)
        if self.compressed.get_subscription_count() > 0:
            jpeg = fill_compressed(self._compressed(), rgb)
            jpeg.header.stamp, jpeg.header.frame_id = stamp, self.frame_id
            self.compressed.publish(jpeg)
