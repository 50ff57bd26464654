"""``ros2 run rps_play play``: the play page, where a person plays against the robot.

Serves http://HOST:PORT/ (aiohttp, :mod:`rps_play.play_server`).  The page shows the camera view
with the hand's skeleton, the read move and its margin (``/gesture/debug_image``, or the camera
itself), the count, the robot's move drawn as a hand, its sentence and face, and the learning
live (the 9 x 3 pathways, errors per minute, the trials).  A held button or arrow key is a
touch: the node publishes forearm skin arrays at 50 Hz while it is held, and the skin reader
makes the reward of them.  ``browser_camera:=true``: the page's own webcam is the eye camera (its
frames are published on ``/icub/cam/left/image_raw``).  "Teach me your hand" collects the frames
of each move, trains a landmark ELM beside the shipped hands, saves it in ``session_dir`` and
switches the ``gesture`` node to it.  Bad messages from the page or the topics are answered with
an error or dropped and counted; they never stop the node.
"""

from __future__ import annotations

import math
import shutil
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import cv2
import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rps_common.eye_publisher import EyePublisher
from rps_common.gesture_data import CLASSES
from rps_common.images import ImageFormatError, colour_frame, decode_image, encode_jpeg
from rps_common.node_health import InputHealth
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare
from rps_common.vocabulary import Move, Outcome
from sensor_msgs.msg import Image
from std_msgs.msg import Float32, Float32MultiArray, String

from rps_common import topics
from rps_play.game_view import GameView, rules_view
from rps_play.play_server import PlayHandlers, PlayServer, PortInUseError
from rps_play.touch import ARMS, TouchPad, skin_values

DEBUG_IMAGE = "/gesture/debug_image"  # the gesture node's annotated frames
VIEW_RATE_HZ = 15.0  # camera view frames a second sent to the page
VIEW_JPEG_QUALITY = 80
STATE_RATE_HZ = 10.0  # the most state messages a second (only when something changed)
DEBUG_FRESH_S = 1.0  # the annotated view is used while it is this fresh; the raw camera after
TEACH_CLASSES = CLASSES  # what "teach me your hand" asks for, in this order (sent to the page)
TEACH_FRAMES = 30  # frames kept of each move while the page collects (one every other frame)
TEACH_HOLDOUT = 0.2  # share of each move's frames held out for the accuracy the page shows


class PlayNode(Node):
    """The page's ROS side."""

    def __init__(self, **kwargs) -> None:
        super().__init__("play", **kwargs)
        host = declare(self, "host", "127.0.0.1", "address the page is served on (loopback: this computer only)")
        port = declare(self, "port", 8080, "port of the page (0: any free one)", lo=0, hi=65535)
        self.browser_camera = declare(
            self, "browser_camera", False, "true: the page's webcam is the eye camera (published on the camera topic)"
        )
        session_dir = declare(self, "session_dir", "", "folder for what the page teaches (frames, models)")
        self.gesture_node = declare(self, "gesture_node", "gesture", "the node whose model_path teaching sets")
        self.session_dir = Path(session_dir) if session_dir else Path.cwd() / "play_session"
        self.view = GameView()
        self.touch = TouchPad()
        self.health = InputHealth(self, "rps_play/play", "play_page")
        self.counts = self.health.counts
        self._lock = threading.Lock()
        self._last_view = 0.0
        self._last_debug = -1e9
        self._sent_version = -1
        self._teach: dict | None = None  # {"label", "until", "kept", "dir"} while collecting
        self._teach_lock = threading.Lock()
        self.teaching = False
        self.taught: dict | None = None
        self._teach_pool = ThreadPoolExecutor(1, thread_name_prefix="teach")  # teaching's landmarks and fit
        self._teach_landmarker = None
        self._teach_read: dict[str, np.ndarray | None] = {}
        qos = topics.qos_profile
        self.skin_pubs = {arm: self.create_publisher(Float32MultiArray, topic, qos(topic))
                          for arm, topic in ARMS.items()}  # fmt: skip
        self.camera_pub = EyePublisher(self) if self.browser_camera else None
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos(topics.DIAGNOSTICS))
        self.create_subscription(String, topics.SPEECH, lambda m: self._event(self.view.on_speech, m.data),
                                 qos(topics.SPEECH))  # fmt: skip
        self.create_subscription(String, topics.ROBOT_MOVE, self.on_robot_move, qos(topics.ROBOT_MOVE))
        self.create_subscription(String, topics.TUTOR_MOVE, self.on_tutor_move, qos(topics.TUTOR_MOVE))
        self.create_subscription(String, topics.ANSWER, self.on_answer, qos(topics.ANSWER))
        self.create_subscription(String, topics.FACE, lambda m: self._event(self.view.on_face, m.data),
                                 qos(topics.FACE))  # fmt: skip
        self.create_subscription(Float32, topics.REWARD, self.on_reward, qos(topics.REWARD))
        self.create_subscription(Float32MultiArray, topics.LEARNER_PATHWAYS, self.on_pathways,
                                 qos(topics.LEARNER_PATHWAYS))  # fmt: skip
        self.create_subscription(Image, DEBUG_IMAGE, self.on_debug_image, qos(topics.SENSOR_DATA))
        self.create_subscription(Image, topics.CAMERA_LEFT, self.on_camera, qos(topics.CAMERA_LEFT))
        self.create_timer(1.0 / topics.SKIN_RATE_HZ, self.publish_touch)
        self.create_timer(1.0 / STATE_RATE_HZ, self.push_state)
        self.create_timer(2.0, lambda: self.diag_pub.publish(self.health.diagnostics()))
        self.param_client = AsyncParameterClient(self, self.gesture_node)
        handlers = PlayHandlers(state=self.state, on_message=self.on_message, on_frame=self.on_browser_frame,
                                robot_hand=robot_hand_png, on_connect=self.on_connect,
                                on_disconnect=self.on_disconnect)  # fmt: skip
        self.server = PlayServer(handlers, host, port)
        try:
            self.server.start()
        except PortInUseError as exc:
            raise ParameterValueError(f"parameter 'port' of node 'play': {exc}") from None
        self.get_logger().info(f"play page at {self.server.url}")

    # ------------------------------------------------------------------ the game's topics
    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _event(self, handler, value) -> None:
        with self._lock:
            handler(value, self.now())

    def _word(self, msg: String, parse, what: str) -> str | None:
        """The message's word if ``parse`` takes it; else dropped, counted and warned about."""
        try:
            return parse(msg.data).word
        except (ValueError, AttributeError):
            self.health.reject(f"bad_{what}", f"ignored a {what} that is not one: {str(msg.data)[:40]!r}")
            return None

    def on_robot_move(self, msg: String) -> None:
        word = self._word(msg, Move.from_word, "move")
        if word is not None:
            self._event(self.view.on_robot_move, word)

    def on_tutor_move(self, msg: String) -> None:
        word = self._word(msg, Move.from_word, "move")
        if word is not None:
            self._event(self.view.on_tutor_move, word)

    def on_answer(self, msg: String) -> None:
        word = self._word(msg, Outcome.from_word, "answer")
        if word is not None:
            self._event(self.view.on_answer, word)

    def on_reward(self, msg: Float32) -> None:
        reward = float(msg.data)
        if not math.isfinite(reward):
            self.health.reject("bad_reward", f"ignored a reward of {reward!r}: not finite")
            return
        self._event(self.view.on_reward, reward)

    def on_pathways(self, msg: Float32MultiArray) -> None:
        try:
            with self._lock:
                self.view.on_pathways(list(msg.data))
        except ValueError as exc:
            self.health.reject("bad_pathways", f"ignored pathways: {exc}")

    def on_debug_image(self, msg: Image) -> None:
        self._last_debug = time.monotonic()
        self._send_view(msg)

    def on_camera(self, msg: Image) -> None:
        if time.monotonic() - self._last_debug > DEBUG_FRESH_S:
            self._send_view(msg)
        if self._teach is not None:
            self._collect(msg)

    def _send_view(self, msg: Image) -> None:
        now = time.monotonic()
        if now - self._last_view < 1.0 / VIEW_RATE_HZ or not self.server.clients:
            return
        try:
            rgb = colour_frame(msg)
        except ImageFormatError as exc:
            self.health.reject("bad_frame", f"dropped a camera frame for the page: {exc}")
            return
        try:
            jpeg = encode_jpeg(rgb, VIEW_JPEG_QUALITY)
        except ImageFormatError:  # OpenCV could not encode it: the page keeps its last picture
            return
        self._last_view = now
        self.server.broadcast(jpeg)

    def push_state(self) -> None:
        with self._lock:
            if self.view.version == self._sent_version:
                return
            self._sent_version = self.view.version
            state = self.view.state()
        self.server.broadcast(state)

    def state(self) -> dict:
        with self._lock:
            state = self.view.state()
        state |= {"touch": {p.arm: p.strength for p in self.touch.held()}, "teaching": self.teaching,
                  "taught": self.taught, "browser_camera": self.browser_camera,
                  "frames_received": self.server.frames_received, "frames_sent": self.server.frames_sent}  # fmt: skip
        return state

    def on_connect(self) -> list[dict]:
        self.get_logger().info("a play page connected")
        return [rules_view(), self.state()]

    def on_disconnect(self, remaining: int) -> None:
        if remaining == 0:  # a key held as the tab closed must not press the robot for ever
            self.touch.release_all()
        self.get_logger().info(f"a play page left ({remaining} open)")

    # ------------------------------------------------------------------ touches
    def publish_touch(self) -> None:
        for press in self.touch.held():
            self._publish_press(press.arm, press.strength)

    def _publish_press(self, arm: str, strength: float) -> None:
        self.skin_pubs[arm].publish(Float32MultiArray(data=skin_values(strength).tolist()))
        self.counts[f"skin_{arm}"] += 1

    # ------------------------------------------------------------------ the page's messages
    def on_message(self, message: dict) -> dict | None:
        """A message from the page; a bad one is counted and raised for the page to hear of."""
        try:
            return self._on_message(message)
        except (ValueError, TypeError, KeyError) as exc:
            self.health.reject("bad_page_message", f"refused a message from the page: {exc}")
            raise

    def _on_message(self, message: dict) -> dict | None:
        kind = message.get("type")
        if kind == "touch":
            arm, down = message.get("arm"), bool(message.get("down"))
            if down:
                strength = float(message.get("strength", 1.0))
                self.touch.press(arm, strength)
                self._publish_press(arm, strength)  # the first sample now, not at the next tick
            else:
                if arm not in ARMS:
                    raise ValueError(f"arm {arm!r}: expected 'left' or 'right'")
                self.touch.release(arm)
            return None
        if kind == "teach":
            return self.on_teach(message)
        raise ValueError(f"unknown message type {kind!r} (touch, teach)")

    def on_browser_frame(self, data: bytes) -> None:
        if self.camera_pub is None:
            self.health.reject("unwanted_frame", "the page sent a webcam frame, but browser_camera is false")
            return
        try:
            rgb = decode_image(data)
        except ImageFormatError:
            self.health.reject("bad_frame", f"dropped a webcam frame from the page: not a JPEG ({len(data)} bytes)")
            return
        self.camera_pub.publish(cv2.resize(rgb, (320, 240), interpolation=cv2.INTER_AREA))

    # ------------------------------------------------------------------ teach me your hand
    def on_teach(self, message: dict) -> dict:
        action = message.get("action")
        if action == "collect":
            label = message.get("label")
            if label not in TEACH_CLASSES:
                raise ValueError(f"label {label!r}: expected one of {', '.join(TEACH_CLASSES)}")
            seconds = float(message.get("seconds", 2.0))
            if not 0.2 <= seconds <= 30.0:
                raise ValueError(f"seconds {seconds}: expected 0.2..30")
            folder = self.session_dir / "teach" / label
            if message.get("first"):
                shutil.rmtree(self.session_dir / "teach", ignore_errors=True)
                self._teach_read = {}
            folder.mkdir(parents=True, exist_ok=True)
            with self._teach_lock:
                self._teach = {"label": label, "until": time.monotonic() + seconds, "kept": 0, "seen": 0,
                               "dir": folder}  # fmt: skip
            return {"type": "collecting", "label": label, "seconds": seconds}
        if action == "train":
            if self.teaching:
                return {"type": "error", "error": "already training"}
            self.teaching = True
            self._teach_pool.submit(self._train, time.monotonic())  # after the frames' landmarks still queued
            return {"type": "training"}
        raise ValueError(f"teach action {action!r}: expected collect or train")

    def _collect(self, msg: Image) -> None:
        with self._teach_lock:
            teach = self._teach
            if teach is None:
                return
            if time.monotonic() > teach["until"] or teach["kept"] >= TEACH_FRAMES:
                self._teach = None
                self.server.broadcast({"type": "collected", "label": teach["label"], "frames": teach["kept"]})
                return
            teach["seen"] += 1
            if teach["seen"] % 2:
                return
            try:
                rgb = colour_frame(msg)
            except ImageFormatError:
                return
            path = teach["dir"] / f"{teach['kept']:03d}.png"
            cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
            teach["kept"] += 1
        # its landmarks now, on the teaching thread: at the end only the fit is left to do
        self._teach_pool.submit(self._read_teach_frame, path, rgb)

    def _read_teach_frame(self, path: Path, rgb: np.ndarray) -> None:
        if self._teach_landmarker is None:
            from rps_perception.hand_landmarker import HandLandmarker
            from rps_perception.landmark_classifier import MIN_PALM_SCORE

            self._teach_landmarker = HandLandmarker(min_palm_score=MIN_PALM_SCORE)
        hand = self._teach_landmarker.find(rgb)
        self._teach_read[str(path)] = None if hand is None else hand.points

    def _train(self, asked: float) -> None:
        from rps_perception.dataset import list_images
        from rps_perception.hand_landmarker import HandLandmarker
        from rps_perception.landmark_classifier import MIN_PALM_SCORE
        from rps_perception.landmark_training import shipped_training_set, train_on_folders

        start = asked  # the page asks once the last move's frames are in: seconds to the model in use
        try:
            items = list_images(self.session_dir / "teach")
            points, labels = shipped_training_set()
            landmarker = self._teach_landmarker or HandLandmarker(min_palm_score=MIN_PALM_SCORE)
            taught = train_on_folders([items], landmarker, points, labels, holdout=TEACH_HOLDOUT,
                                      known=self._teach_read)  # fmt: skip
            n = len(list(self.session_dir.glob("taught_model_*.npz")))
            path = self.session_dir / f"taught_model_{n + 1}.npz"
            taught.model.meta.update(data=[str(self.session_dir / "teach")], beside_shipped=True, report=taught.report)
            taught.model.save(path)
            result = taught.report.get("held_out_accuracy", {})
            in_use = self._use_model(path)
            self.taught = {"type": "taught", "model": str(path), "in_use": in_use,
                           "accuracy": result.get("accuracy"), "per_class": result.get("per_class", {}),
                           "frames": taught.report["frames"], "no_hand": taught.report["no_hand_in_training_frames"],
                           "seconds": round(time.monotonic() - start, 2)}  # fmt: skip
            self.get_logger().info(f"taught a model from {taught.report['frames']} frames: {path}")
        except Exception as exc:  # noqa: BLE001 - the page hears what went wrong; the node goes on
            self.taught = {"type": "taught", "error": f"{type(exc).__name__}: {exc}"}
            self.get_logger().warning(f"teaching failed: {exc}")
        finally:
            self.teaching = False
        self.server.broadcast(self.taught)

    def _use_model(self, path: Path) -> bool:
        """Set the gesture node's model_path; True once it took the model."""
        if not self.param_client.wait_for_services(timeout_sec=2.0):
            self.get_logger().warning(f"node {self.gesture_node!r} is not there: the model is saved, not in use")
            return False
        future = self.param_client.set_parameters([Parameter("model_path", value=str(path))])
        deadline = time.monotonic() + 10.0
        while not future.done() and time.monotonic() < deadline:  # the node's executor completes it
            time.sleep(0.01)
        if not future.done():
            return False
        results = future.result().results
        if results and not results[0].successful:
            self.get_logger().warning(f"the gesture node refused the model: {results[0].reason}")
        return bool(results) and results[0].successful

    def destroy_node(self) -> None:
        self.touch.release_all()
        self._teach_pool.shutdown(wait=False, cancel_futures=True)
        self.server.stop()
        super().destroy_node()


def robot_hand_png(move: str) -> bytes | None:
    """The robot's move drawn as a hand, as PNG; None for a word that is not a move."""
    from rps_tutor_sim.hand_renderer import hand_picture

    try:
        picture = hand_picture(Move.from_word(move))
    except ValueError:
        return None
    ok, png = cv2.imencode(".png", cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
    return png.tobytes() if ok else None


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_play play``."""
    return spin_node(PlayNode, args, "play")


if __name__ == "__main__":
    sys.exit(main())
