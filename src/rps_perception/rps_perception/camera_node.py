"""``ros2 run rps_perception camera``: a real camera (or a video, or a folder of photos) as the
iCub's left eye.

Publishes ``/icub/cam/left/image_raw`` (sensor_msgs/Image, 320x240 rgb8, sensor-data QoS), and
its JPEG on ``.../image_raw/compressed`` while that has subscribers, at ``rate_hz`` from
``source``: a webcam (``0``, ``/dev/video0``) for a person playing in the simulated tutor's
place, a video file, or a folder of photos, each held for ``hold_s`` with a blank ``gap_s``
between them (:mod:`rps_perception.camera_source`).  A camera that stops giving frames is
warned about (rate-limited) and opened again; a video or folder that is not looped ends the
node when it has been shown.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.eye_publisher import EyePublisher
from rps_common.node_health import InputHealth
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare

from rps_common import topics
from rps_perception.camera_source import ImageFolderSource, SourceError, open_source


class CameraNode(Node):
    """Frames from a camera, a video or photos out on the eye camera's topic."""

    def __init__(self, **kwargs) -> None:
        super().__init__("camera", **kwargs)
        source = declare(self, "source", "0", "camera index or device path, video file, folder of photos, or one photo")
        rate = declare(self, "rate_hz", 30.0, "frames published per second", lo=0.5, hi=120.0)
        loop = declare(self, "loop", True, "start a video or the photos again from the first at the end")
        hold = declare(self, "hold_s", 1.5, "s each photo of a folder is shown (a tutor shows a move for about 1.5 s)",
                       lo=0.05, hi=60.0)  # fmt: skip
        gap = declare(self, "gap_s", 1.0, "s of blank frames between two photos (the hand dropped)", lo=0.0, hi=60.0)
        self.frame_id = declare(self, "frame_id", "icub_left_eye", "header.frame_id of the frames")
        try:
            self.source = open_source(source, loop=loop, hold_frames=max(1, round(hold * rate)),
                                      gap_frames=round(gap * rate))  # fmt: skip
        except SourceError as exc:
            raise ParameterValueError(f"parameter 'source' of node 'camera': {exc}") from None
        self.health = InputHealth(self, "rps_perception/camera", self.source.description)
        self.counts = self.health.counts
        for why in getattr(self.source, "skipped", []):
            self.health.reject("unreadable_photo", f"left out {why}")
        self.eye = EyePublisher(self, self.frame_id)
        self.diag_pub = self.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, topics.qos_profile(topics.DIAGNOSTICS)
        )
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(2.0, self.publish_diagnostics)
        self._reopened = 0
        what = (f"{len(self.source.paths)} photos" if isinstance(self.source, ImageFolderSource)
                else self.source.description)  # fmt: skip
        self.get_logger().info(f"publishing {what} on {topics.CAMERA_LEFT} at {rate:g} Hz")

    @property
    def finished(self) -> bool:
        """A video or folder shown to its end (without ``loop``)."""
        return self.source.finished

    def on_tick(self) -> None:
        """Publish the source's next frame, if it has one."""
        if self.source.finished:
            return
        try:
            rgb = self.source.read()
        except Exception as exc:  # noqa: BLE001 - a bad frame from a driver must not kill the node
            self.health.reject("bad_frame", f"dropped a frame of {self.source.description}: "
                                            f"{type(exc).__name__}: {exc}")  # fmt: skip
            return
        if rgb is None:
            if self.source.finished:
                self.get_logger().info(f"{self.source.description}: all {self.source.frames} frames published")
            else:
                self.health.reject("no_frame", f"{self.source.description} gave no frame")
            reopened = getattr(self.source, "reopened", 0)
            if reopened != self._reopened:
                self._reopened = reopened
                self.get_logger().warning(f"{self.source.description} opened again after it gave no frames")
            return
        self.eye.publish(rgb)
        self.counts["published"] += 1

    def publish_diagnostics(self) -> None:
        """Counters of frames published and of frames a camera did not give, on /diagnostics."""
        self.diag_pub.publish(self.health.diagnostics())

    def destroy_node(self) -> None:
        self.source.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_perception camera``."""
    return spin_node(CameraNode, args, "camera", until=lambda node: node.finished)


if __name__ == "__main__":
    sys.exit(main())
