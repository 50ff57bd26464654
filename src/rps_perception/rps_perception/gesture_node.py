"""``ros2 run rps_perception gesture``: the tutor's move from the iCub's left eye camera.

Subscribes to ``/icub/cam/left/image_raw`` (sensor-data QoS), classifies every frame and
publishes one ``/rps/tutor_move`` per shown gesture once its class is stable; nothing while no
hand is seen.  ``front_end`` chooses the reader: ``landmarks`` (the default, for a real camera:
MediaPipe's hand landmarks, tracked from frame to frame, read by an ELM) or ``skin`` (the
paper's skin-colour filter + ELM, which reads the simulated tutor's rendered frames best).
Bad frames are dropped with a rate-limited warning saying what was wrong, and counted on
``/diagnostics``; the node never dies of its input.
"""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rps_common.images import (
    CAMERA_HEIGHT,
    CAMERA_WIDTH,
    ImageFormatError,
    colour_frame,
    compressed_to_rgb,
    fill_image,
)  # fmt: skip
from rps_common.node_health import InputHealth
from rps_common.node_log import session_info
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare
from sensor_msgs.msg import CompressedImage, Image
from std_msgs.msg import String

from rps_common import topics
from rps_perception.classifier import (
    BALANCE_LOOK,
    DARK_LOOK,
    MIN_MARGIN,
    PART_RELOOK_MARGIN,
    RELOOK_MARGIN,
    RETRY_SKIN_FILTERS,
    GestureClassifier,
    GestureResult,
    limit_blas_threads,
)
from rps_perception.dataset import fit_to_camera
from rps_perception.elm import ModelFileError
from rps_perception.landmark_classifier import MIN_MARGIN as LANDMARK_MIN_MARGIN
from rps_perception.landmark_classifier import LandmarkClassifier
from rps_perception.landmark_models import LandmarkModelError
from rps_perception.overlay import annotated
from rps_perception.stability import GestureDebouncer


class GestureNode(Node):
    """Frames in, one move per shown gesture out."""

    def __init__(self, **kwargs) -> None:
        super().__init__("gesture", **kwargs)
        front_end = declare(
            self, "front_end", "landmarks",
            "landmarks: hand landmarks + ELM (real cameras); skin: skin-colour filter + ELM (rendered frames)",
            choices=("landmarks", "skin"),
        )
        model_path = declare(
            self, "model_path", "", "ELM model file of the chosen front end; empty for the one shipped in the package"
        )
        landmark_margin = declare(
            self, "landmark_min_margin", LANDMARK_MIN_MARGIN,
            "landmarks: best-over-runner-up ELM margin at or below which a hand shows no move", lo=0.0, hi=2.0,
        )
        stable = declare(self, "stable_frames", 4, "frames of one class in a row before it is published", lo=1, hi=60)
        release = declare(self, "release_frames", 3, "frames without a hand that end a showing", lo=1, hi=120)
        min_margin = declare(
            self, "min_margin", MIN_MARGIN, "ELM hand-over-none margin at or below which a frame shows no hand",
            lo=-5.0, hi=5.0,
        )
        retry = declare(
            self, "retry_skin_boxes", True,
            "look again through a wider and a narrower skin box at a frame without a hand (more accurate, slower)",
        )
        segments = declare(
            self, "segment_look", True,
            "then cut the skin mask along colour edges (graph segments) at a frame without a hand"
            " (more accurate, slower)",
        )
        dark = declare(
            self, "dark_look", DARK_LOOK,
            "then look at a dark frame without a hand brightened (finds hands in dim light; slower on dark"
            " frames)",
        )
        balance = declare(
            self, "balance_look", BALANCE_LOOK,
            "last, look at a frame without a hand whose colours are cast with its white balanced (finds hands"
            " under tinted light; slower)",
        )
        relook = declare(
            self, "relook_margin", RELOOK_MARGIN,
            "look again through the retry boxes at a hand found by a margin under this, and take the clearest"
            " (0: never; more accurate, slower)",
            lo=0.0, hi=5.0,
        )
        part_relook = declare(
            self, "part_relook_margin", PART_RELOOK_MARGIN,
            "look again as relook_margin does at a hand that is a colour-split part of a region, found by a"
            " margin under this (0: never)",
            lo=0.0, hi=5.0,
        )
        debug = declare(
            self, "debug_image", False,
            "also publish every frame with the read class, its margin and the hand's box drawn on it, on"
            " ~/debug_image (to watch what the robot sees)",
        )
        self.fit_other_sizes = declare(
            self, "fit_other_sizes", False, "fit frames of other sizes to 320x240 instead of dropping them"
        )
        self.image_transport = declare(
            self, "image_transport", "raw", "the camera stream read: raw (image_raw) or compressed (its JPEG)",
            choices=("raw", "compressed"),
        )  # fmt: skip
        if front_end == "landmarks":  # frames of a camera come in order: follow the hand
            self._make = lambda path: LandmarkClassifier(path or None, min_margin=landmark_margin, track=True)
        else:
            self._make = lambda path: GestureClassifier(
                path or None, min_margin=min_margin, retry_skins=RETRY_SKIN_FILTERS if retry else (),
                relook_margin=relook, segments=segments, part_relook_margin=part_relook, dark_look=dark,
                balance_look=balance,
            )  # fmt: skip
        try:
            self.classifier = self._make(model_path)
        except (ModelFileError, LandmarkModelError, ValueError) as exc:
            raise ParameterValueError(f"parameter 'model_path' of node 'gesture': {exc}") from None
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.debouncer = GestureDebouncer(stable, release)
        self.health = InputHealth(self, "rps_perception/gesture", "icub_left_eye")
        self.counts = self.health.counts
        self.pub = self.create_publisher(String, topics.TUTOR_MOVE, topics.qos_profile(topics.TUTOR_MOVE))
        self.diag_pub = self.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, topics.qos_profile(topics.DIAGNOSTICS)
        )
        self.debug_pub = (self.create_publisher(Image, "~/debug_image", topics.qos_profile(topics.SENSOR_DATA))
                          if debug else None)  # fmt: skip
        if self.image_transport == "compressed":  # a recorded live session's frames (JPEG)
            self.create_subscription(CompressedImage, topics.CAMERA_LEFT_COMPRESSED, self.on_image,
                                     topics.qos_profile(topics.CAMERA_LEFT_COMPRESSED))  # fmt: skip
        else:
            self.create_subscription(Image, topics.CAMERA_LEFT, self.on_image, topics.qos_profile(topics.CAMERA_LEFT))
        self.create_timer(2.0, self.publish_diagnostics)
        self._last: tuple[np.ndarray, GestureResult] | None = None  # the last frame classified, its answer

    def on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """A new ``model_path`` at run time (the play page's "teach me your hand"): the model is
        loaded and used from the next frame on; a file that is not a model of this front end is
        refused with the reason, and the old model stays."""
        for param in params:
            if param.name == "model_path":
                try:
                    classifier = self._make(param.value)
                except (ModelFileError, LandmarkModelError, ValueError) as exc:
                    return SetParametersResult(successful=False, reason=str(exc))
                self.classifier, self._last = classifier, None
                self.debouncer.reset()
                self.get_logger().info(f"gesture model now {param.value or 'the shipped one'}")
        return SetParametersResult(successful=True)

    def on_image(self, msg: Image) -> None:
        """Classify one frame; publish the move when a showing becomes stable."""
        self.counts["frames"] += 1
        try:
            rgb = self.decode(msg)
        except ImageFormatError as exc:
            self.health.reject("bad_frame", f"dropped a camera frame: {exc}")
            return
        except Exception as exc:  # noqa: BLE001 - a frame must never kill the node
            self.health.reject("bad_frame", f"dropped an undecodable camera frame: {type(exc).__name__}: {exc}")
            return
        if self._last is not None and np.array_equal(rgb, self._last[0]):
            result = self._last[1]  # a frame the same as the last (a frozen or simulated camera, a
            self.counts["repeated_frames"] += 1  # replayed still): the same answer, not made again
        else:
            result = self.classifier.classify(rgb)
            self._last = (rgb.copy(), result)
        self.counts[f"seen_{result.label}"] += 1
        if self.debug_pub is not None:
            shown = fill_image(Image(), annotated(rgb, result))
            shown.header = msg.header
            self.debug_pub.publish(shown)
        move = self.debouncer.update(result.label)
        if move is not None:
            self.pub.publish(String(data=move))
            self.counts["published"] += 1
            session_info(self, f"tutor shows {move} (margin {result.margin:.2f})")

    def decode(self, msg: Image):
        """rgb array of a frame, or ImageFormatError saying what is wrong with it."""
        size = None if self.fit_other_sizes else (CAMERA_WIDTH, CAMERA_HEIGHT)
        if isinstance(msg, CompressedImage):
            rgb = compressed_to_rgb(msg)
            if size is not None and (rgb.shape[1], rgb.shape[0]) != size:
                raise ImageFormatError(f"size {rgb.shape[1]}x{rgb.shape[0]}, expected {size[0]}x{size[1]}")
        else:
            rgb = colour_frame(msg, expect_size=size)
        return fit_to_camera(rgb) if self.fit_other_sizes else rgb

    def publish_diagnostics(self) -> None:
        """Counters of frames, classes, publications and rejections on /diagnostics."""
        self.diag_pub.publish(self.health.diagnostics())


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_perception gesture``."""
    limit_blas_threads()  # a frame's products are too small to share out (classifier.FRAME_BLAS_THREADS)
    return spin_node(GestureNode, args, "gesture")

if __name__ == "__main__":
    sys.exit(main())
