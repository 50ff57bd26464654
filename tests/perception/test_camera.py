"""The camera source (a webcam, a video file, a folder of photos) and its node: real photos in,
moves out of the gesture node."""

from pathlib import Path

import cv2
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rosutil import ros_context, spin_until
from rps_common.images import compressed_to_rgb, image_to_array
from rps_common.ros_params import ParameterValueError
from rps_perception.camera_node import CameraNode
from rps_perception.camera_source import (
    BLANK_GREY,
    CaptureSource,
    ImageFolderSource,
    SourceError,
    camera_frame,
    open_source,
)
from rps_perception.gesture_node import GestureNode
from sensor_msgs.msg import CompressedImage, Image
from std_msgs.msg import String

from rps_common import topics
from rps_perception import camera_source

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


def _photos(folder: Path, colours: list[tuple[int, int, int]], size=(200, 100)) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i, c in enumerate(colours):
        p = folder / f"{i:02d}.png"
        cv2.imwrite(str(p), np.full((size[1], size[0], 3), c[::-1], np.uint8))  # written as BGR
        out.append(p)
    return out


def test_frames_are_the_cameras_size_and_rgb_from_any_image():
    bgr = np.zeros((480, 640, 3), np.uint8)
    bgr[..., 0] = 200  # blue in OpenCV's order
    f = camera_frame(bgr)
    assert f.shape == (240, 320, 3) and f.dtype == np.uint8 and (f[120, 160] == [0, 0, 200]).all()
    assert camera_frame(np.full((50, 50), 7, np.uint8)).shape == (240, 320, 3)
    bgra = np.zeros((240, 320, 4), np.uint8)
    bgra[..., 2] = 90
    assert (camera_frame(bgra)[0, 0] == [90, 0, 0]).all()
    with pytest.raises(SourceError, match="8-bit"):
        camera_frame(np.zeros((240, 320, 3), np.uint16))
    with pytest.raises(SourceError, match="channels"):
        camera_frame(np.zeros((240, 320, 2), np.uint8))


def test_a_folder_shows_each_photo_for_its_hold_then_a_blank_gap(tmp_path):
    paths = _photos(tmp_path / "p", [(255, 0, 0), (0, 255, 0)])
    (tmp_path / "p" / "broken.jpg").write_bytes(b"not an image")
    src = ImageFolderSource(tmp_path / "p", hold_frames=3, gap_frames=2, loop=False)
    assert src.paths == paths and len(src.skipped) == 1 and "broken.jpg" in src.skipped[0]
    frames, shown = [], []
    while (f := src.read()) is not None:
        frames.append(f[120, 160].tolist())
        shown.append(src.showing())
    grey = [BLANK_GREY] * 3
    assert frames == [[255, 0, 0]] * 3 + [grey] * 2 + [[0, 255, 0]] * 3 + [grey] * 2
    assert shown == [paths[0]] * 3 + [None] * 2 + [paths[1]] * 3 + [None] * 2
    assert src.finished and src.read() is None

    looped = ImageFolderSource(tmp_path / "p", hold_frames=1, gap_frames=0, loop=True)
    assert [looped.read()[0, 0, 1] for _ in range(5)] == [0, 255, 0, 255, 0] and not looped.finished


def test_one_photo_is_shown_like_a_folder_of_one(tmp_path):
    photo = _photos(tmp_path, [(10, 200, 30)])[0]
    src = open_source(str(photo), hold_frames=2, gap_frames=1, loop=True)
    assert isinstance(src, ImageFolderSource) and src.paths == [photo] and src.description == f"photo {photo}"
    assert [int(src.read()[0, 0, 1]) for _ in range(6)] == [200, 200, BLANK_GREY] * 2 and not src.finished


def test_a_folder_without_a_readable_image_is_refused(tmp_path):
    (tmp_path / "e").mkdir()
    (tmp_path / "e" / "x.png").write_bytes(b"")
    with pytest.raises(SourceError, match=r"no readable images .* \(1 unreadable\)"):
        ImageFolderSource(tmp_path / "e", 3, 1)
    with pytest.raises(SourceError, match="hold_frames"):
        ImageFolderSource(PHOTOS, 0, 1)


def _video(path: Path, n: int) -> Path:
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (160, 120))
    assert w.isOpened()
    for i in range(n):
        w.write(np.full((120, 160, 3), 30 * i, np.uint8))
    w.release()
    return path


def test_a_video_plays_to_its_end_or_loops(tmp_path):
    video = _video(tmp_path / "v.avi", 4)
    once = open_source(str(video), loop=False)
    assert isinstance(once, CaptureSource) and not once.is_device
    levels = []
    while (f := once.read()) is not None:
        assert f.shape == (240, 320, 3)
        levels.append(int(f[120, 160, 0]))
    assert once.finished and len(levels) == 4 and levels == sorted(levels)
    looped = open_source(str(video), loop=True)
    assert sum(looped.read() is not None for _ in range(10)) == 10 and looped.frames == 10
    junk = tmp_path / "junk.avi"
    junk.write_bytes(b"not a video")
    with pytest.raises(SourceError, match="cannot open video"):
        open_source(str(junk))


class FlakyCamera:
    """A stand-in for cv2.VideoCapture on a device: gives frames while ``alive[0]``."""

    opened: list = []

    def __init__(self, target, alive):
        self.alive = alive
        FlakyCamera.opened.append(target)

    def isOpened(self):
        return True

    def read(self):
        return (True, np.zeros((240, 320, 3), np.uint8)) if self.alive[0] else (False, None)

    def release(self):
        pass


def test_a_camera_that_stops_giving_frames_is_opened_again(monkeypatch):
    alive = [True]
    FlakyCamera.opened = []
    src = open_source("2", capture=lambda target: FlakyCamera(target, alive))
    assert isinstance(src, CaptureSource) and src.is_device and src.description == "camera 2"
    assert src.read() is not None
    alive[0] = False
    for _ in range(camera_source.REOPEN_AFTER_FAILURES):
        assert src.read() is None
    assert src.reopened == 1 and FlakyCamera.opened == [2, 2] and not src.finished
    alive[0] = True
    assert src.read() is not None and src.failures == 0


def test_sources_that_cannot_be_opened_say_why(tmp_path):
    with pytest.raises(SourceError, match="empty source"):
        open_source("  ")
    with pytest.raises(SourceError, match="no such device, file or folder"):
        open_source(str(tmp_path / "nothing"))
    with pytest.raises(SourceError, match="no camera device /dev/video99"):
        open_source("/dev/video99")
    closed = type("Closed", (), {"isOpened": lambda self: False, "release": lambda self: None})
    with pytest.raises(SourceError, match="cannot open camera 0"):
        open_source("0", capture=lambda target: closed())


# what each front end reads in tests/data/real_photos, photo by photo: the 8 open hands of paper/
# and nothing for none/, except that the landmark front end finds the footballer's own open hand
# in none/messi5.jpg (40 px at 320x240; the skin front end does not, see SOURCES.md)
READ_IN_REAL_PHOTOS = {"skin": ["paper"] * 8, "landmarks": ["paper"] * 9}


@pytest.mark.parametrize("front_end", sorted(READ_IN_REAL_PHOTOS))
def test_the_camera_node_shows_real_photos_and_the_gesture_node_reads_them(front_end):
    """The photos, each held 12 frames with 6 blank frames between, through the gesture node:
    one "paper" per photo of a hand, nothing for the photos without one."""
    with ros_context() as (ctx, ex):
        camera = CameraNode(context=ctx, parameter_overrides=[
            Parameter("source", value=str(PHOTOS)), Parameter("rate_hz", value=60.0),
            Parameter("hold_s", value=0.2), Parameter("gap_s", value=0.1), Parameter("loop", value=False)])  # fmt: skip
        gesture = GestureNode(context=ctx, parameter_overrides=[Parameter("stable_frames", value=4),
                                                                Parameter("front_end", value=front_end)])
        got, frames = [], []
        gesture.create_subscription(String, topics.TUTOR_MOVE, lambda m: got.append(m.data),
                                    topics.qos_profile(topics.TUTOR_MOVE))  # fmt: skip
        gesture.create_subscription(Image, topics.CAMERA_LEFT, frames.append, topics.qos_profile(topics.CAMERA_LEFT))
        ex.add_node(camera)
        ex.add_node(gesture)
        assert spin_until(ex, lambda: camera.finished, timeout=60)
        spin_until(ex, lambda: False, timeout=0.5)
        n_photos = len(camera.source.paths)
        assert n_photos == 11 and camera.counts["published"] == n_photos * 18
        assert got == READ_IN_REAL_PHOTOS[front_end]
        assert gesture.counts["rejected"] == 0 and len(frames) > 0
        first = frames[0]
        assert (first.width, first.height, first.encoding, first.header.frame_id) == (320, 240, "rgb8", "icub_left_eye")
        assert image_to_array(first).shape == (240, 320, 3)
        camera.destroy_node()
        gesture.destroy_node()


def test_the_gesture_node_reads_the_cameras_jpeg_stream_as_it_reads_the_raw_one():
    """image_transport:=compressed: the same photos, as the JPEG a live session records, give the
    same moves; the camera encodes them only while the compressed stream has a subscriber."""
    with ros_context() as (ctx, ex):
        camera = CameraNode(context=ctx, parameter_overrides=[
            Parameter("source", value=str(PHOTOS)), Parameter("rate_hz", value=60.0),
            Parameter("hold_s", value=0.2), Parameter("gap_s", value=0.1), Parameter("loop", value=False)])  # fmt: skip
        assert camera.eye.compressed.get_subscription_count() == 0
        gesture = GestureNode(context=ctx, parameter_overrides=[Parameter("stable_frames", value=4),
                                                                Parameter("image_transport", value="compressed")])
        got, jpegs = [], []
        gesture.create_subscription(String, topics.TUTOR_MOVE, lambda m: got.append(m.data),
                                    topics.qos_profile(topics.TUTOR_MOVE))  # fmt: skip
        gesture.create_subscription(CompressedImage, topics.CAMERA_LEFT_COMPRESSED, jpegs.append,
                                    topics.qos_profile(topics.CAMERA_LEFT_COMPRESSED))  # fmt: skip
        ex.add_node(camera)
        ex.add_node(gesture)
        assert spin_until(ex, lambda: camera.finished, timeout=60)
        spin_until(ex, lambda: False, timeout=0.5)
        assert got == READ_IN_REAL_PHOTOS["landmarks"]
        assert gesture.counts["rejected"] == 0 and gesture.counts["frames"] > 0
        assert jpegs and jpegs[0].format == "rgb8; jpeg compressed bgr8" and bytes(jpegs[0].data[:2]) == b"\xff\xd8"
        assert compressed_to_rgb(jpegs[0]).shape == (240, 320, 3)
        camera.destroy_node()
        gesture.destroy_node()


class ScriptedCamera:
    """A stand-in for cv2.VideoCapture on a device that gives ``script``'s frames in turn (None:
    no frame), then the last one for ever."""

    script: list = []

    def __init__(self, target):
        self.target = target

    def isOpened(self):
        return True

    def read(self):
        frame = ScriptedCamera.script.pop(0) if len(ScriptedCamera.script) > 1 else ScriptedCamera.script[0]
        return (frame is not None), frame

    def release(self):
        pass


def test_the_camera_node_drops_what_a_camera_gives_wrong_and_goes_on(monkeypatch):
    good = np.full((480, 640, 3), 90, np.uint8)
    ScriptedCamera.script = [good, np.zeros((480, 640), np.uint16), None, np.zeros((480, 640, 2), np.uint8),
                             np.zeros((0, 0, 3), np.uint8), good]  # fmt: skip
    monkeypatch.setattr(cv2, "VideoCapture", ScriptedCamera)
    with ros_context() as (ctx, ex):
        camera = CameraNode(context=ctx, parameter_overrides=[Parameter("source", value="0"),
                                                                Parameter("rate_hz", value=100.0)])  # fmt: skip
        got = []
        camera.create_subscription(Image, topics.CAMERA_LEFT, got.append, topics.qos_profile(topics.CAMERA_LEFT))
        ex.add_node(camera)
        assert spin_until(ex, lambda: len(got) >= 3, timeout=10)
        assert camera.counts["rejected_bad_frame"] == 3 and camera.counts["rejected_no_frame"] == 1
        assert not camera.finished and camera.source.description == "camera 0"
        assert all((m.width, m.height) == (320, 240) for m in got)
        camera.destroy_node()


def test_the_camera_node_refuses_a_source_it_cannot_open(tmp_path):
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match="parameter 'source' of node 'camera': no such"):
            CameraNode(context=ctx, parameter_overrides=[Parameter("source", value=str(tmp_path / "no"))])
