"""The preliminary teaching phase (rps-collect-gestures): frames from a camera or a video, labelled
live or by time, written as an image folder that the trainer and the evaluator read."""

from pathlib import Path

import cv2
import numpy as np
import pytest
from rps_perception.camera_source import CaptureSource, open_source
from rps_perception.collect import (
    CollectError,
    FrameWriter,
    Segment,
    next_index,
    parse_classes,
    parse_segments,
    record_live,
    record_segments,
)
from rps_perception.dataset import list_images, read_rgb
from rps_perception.landmark_classifier import LandmarkClassifier

from rps_perception import collect, collect_gestures

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


class Counting:
    """A live source whose frame k is filled with k (mod 256); None for ``gaps`` reads before
    each frame; ``finished`` after ``n`` frames."""

    def __init__(self, n: int = 10_000, gaps: int = 0) -> None:
        self.n, self.gaps, self.k, self.finished, self._gap = n, gaps, 0, False, 0

    def read(self):
        if self.k >= self.n:
            self.finished = True
            return None
        if self._gap < self.gaps:
            self._gap += 1
            return None
        self._gap = 0
        self.k += 1
        return np.full((240, 320, 3), (self.k - 1) % 256, np.uint8)


def _levels(folder: Path) -> list[int]:
    return [int(read_rgb(p)[0, 0, 0]) for p in sorted(folder.glob("*.png"))]


def test_segments_are_parsed_in_time_order_and_bad_ones_say_what_is_wrong():
    assert parse_segments("rock=2.5-6, none=0-2") == [Segment("none", 0.0, 2.0), Segment("rock", 2.5, 6.0)]
    for spec, match in [("rock=2-1", "ends before it starts"), ("stone=0-1", "unknown class 'stone'"),
                        ("rock=0-2,paper=1.5-3", "overlap"), ("rock:0-2", "not class=start-end"),
                        ("rock=1..2-3", "not a number"), (" , ", "no segments")]:  # fmt: skip
        with pytest.raises(CollectError, match=match):
            parse_segments(spec)
    assert parse_classes("paper, none") == ("paper", "none")
    with pytest.raises(CollectError, match="named twice"):
        parse_classes("rock,rock")
    with pytest.raises(CollectError, match="unknown class 'fist'"):
        parse_classes("fist")


def test_the_writer_adds_to_a_folder_without_overwriting_and_leaves_no_partial_file(tmp_path):
    (tmp_path / "rock").mkdir()
    (tmp_path / "rock" / "t_00003.png").write_bytes(b"an earlier take")
    (tmp_path / "rock" / "other_00009.png").write_bytes(b"another prefix")
    assert next_index(tmp_path / "rock", "t") == 4
    writer = FrameWriter(tmp_path, "t")
    frame = np.zeros((240, 320, 3), np.uint8)
    frame[:, :, 0] = 200  # red: a channel swap would show
    first, second = writer.write("rock", frame), writer.write("rock", frame)
    assert [first.name, second.name] == ["t_00004.png", "t_00005.png"]
    assert (tmp_path / "rock" / "t_00003.png").read_bytes() == b"an earlier take"
    assert np.array_equal(read_rgb(first), frame) and writer.written == [first, second]
    assert not list(tmp_path.rglob(".*"))  # no temporary file left
    with pytest.raises(CollectError, match="prefix"):
        FrameWriter(tmp_path, "../up")


def test_a_live_take_prompts_each_class_and_keeps_one_frame_in_every(tmp_path):
    asked = []
    take = record_live(Counting(gaps=1), FrameWriter(tmp_path, "t"), ("rock", "none"), frames=3, every=2,
                       prompt=asked.append)  # fmt: skip
    assert asked == ["rock", "none"] and take.kept == {"rock": 3, "none": 3} and not take.stopped
    # each class counts its frames afresh
    assert _levels(tmp_path / "rock") == [0, 2, 4] and _levels(tmp_path / "none") == [5, 7, 9]
    assert take.total == 6 and len(take.paths) == 6


def test_a_live_take_that_loses_its_camera_keeps_what_it_wrote(tmp_path, monkeypatch):
    take = record_live(Counting(n=5), FrameWriter(tmp_path / "a", "t"), ("rock", "paper"), frames=4, every=1)
    assert take.kept == {"rock": 4, "paper": 1} and "ended during paper (1 of 4" in take.stopped
    assert len(list((tmp_path / "a").rglob("*.png"))) == 5
    monkeypatch.setattr(collect, "MAX_EMPTY_READS", 7)
    silent = Counting(gaps=10**9)
    take = record_live(silent, FrameWriter(tmp_path / "b", "t"), ("rock",), frames=2)
    assert take.kept == {"rock": 0} and "no frame came in 7 reads" in take.stopped
    with pytest.raises(CollectError, match="at least 1"):
        record_live(Counting(), FrameWriter(tmp_path, "t"), frames=0)


def _video(path: Path, frames: list[np.ndarray], fps: float = 10) -> Path:
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    assert writer.isOpened()
    for f in frames:
        writer.write(cv2.cvtColor(f, cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def test_a_video_is_labelled_by_its_time_ranges(tmp_path):
    video = _video(tmp_path / "v.avi", [np.full((120, 160, 3), 8 * i, np.uint8) for i in range(30)])
    source = open_source(str(video), loop=False)
    assert isinstance(source, CaptureSource) and source.fps == pytest.approx(10)
    take = record_segments(source, FrameWriter(tmp_path / "out", "v"), parse_segments("none=0-1,rock=1.5-2.5"),
                           source.fps, every=2)  # fmt: skip
    assert take.kept == {"none": 5, "rock": 5} and not take.stopped
    # frames 0, 2, .. 8 (0.0-0.8 s) and 15, 17, .. 23 (1.5-2.3 s); MJPG keeps a flat grey within a few levels
    assert np.allclose(_levels(tmp_path / "out" / "none"), [0, 16, 32, 48, 64], atol=3)
    assert np.allclose(_levels(tmp_path / "out" / "rock"), [120, 136, 152, 168, 184], atol=3)
    short = record_segments(open_source(str(video), loop=False), FrameWriter(tmp_path / "s", "v"),
                            parse_segments("paper=2-5"), 10.0, every=1)  # fmt: skip
    assert short.kept == {"paper": 10} and "recording ended at 3.00 s" in short.stopped
    with pytest.raises(CollectError, match="give --fps"):
        record_segments(Counting(), FrameWriter(tmp_path, "v"), parse_segments("rock=0-1"), 0.0)


def test_frames_of_a_real_hand_collected_from_a_video_are_read_by_the_classifier(tmp_path, capsys):
    hand = cv2.resize(read_rgb(PHOTOS / "paper" / "handSrc.jpg"), (320, 240))
    nobody = cv2.resize(read_rgb(PHOTOS / "none" / "230501201_1.jpg"), (320, 240))  # a portrait, no hand
    video = _video(tmp_path / "take.avi", [nobody] * 10 + [hand] * 12, fps=10)
    rc = collect_gestures.main(["--source", str(video), "--out", str(tmp_path / "mine"), "--prefix", "t",
                                "--segments", "none=0-0.9,paper=1.1-2.2", "--every", "3"])  # fmt: skip
    assert rc == 0
    out = capsys.readouterr().out  # the take is read back by the shipped model
    assert "none: 3 of 3 read right" in out and "paper: 4 of 4 read right" in out
    items = list_images(tmp_path / "mine")
    assert sorted({c for _, c in items}) == ["none", "paper"] and len(items) == 3 + 4
    clf = LandmarkClassifier()  # the front end the take was checked with
    assert [clf.classify(read_rgb(p)).label for p, _ in items] == [c for _, c in items]


class FakeCamera:
    """cv2.VideoCapture on a device that gives a grey frame on every read."""

    def __init__(self, target):
        self.k = 0

    def isOpened(self):
        return True

    def read(self):
        self.k += 1
        return True, np.full((480, 640, 3), self.k % 256, np.uint8)

    def get(self, prop):
        return 30.0

    def release(self):
        pass


def test_the_command_line_takes_a_live_camera_and_refuses_what_it_cannot_label(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(collect_gestures, "open_source",
                        lambda spec, loop: open_source(spec, loop=loop, capture=FakeCamera))  # fmt: skip
    rc = collect_gestures.main(["--source", "0", "--out", str(tmp_path / "live"), "--frames", "5", "--every", "2",
                                "--countdown", "0", "--no-enter", "--prefix", "t"])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0 and "show ROCK" in out and "show NO HAND" in out and "20 frames written" in out
    assert {c: len(list((tmp_path / "live" / c).glob("t_*.png"))) for c in collect.CLASSES} == dict.fromkeys(
        collect.CLASSES, 5
    )
    for argv, message in [
        (["--source", "0", "--segments", "rock=0-1"], "labels a recording by time"),
        (["--source", str(PHOTOS), "--classes", "rock"], "photos are labelled by putting them in DIR/<class>/"),
        (["--source", "0", "--segments", "rock=3-1"], "ends before it starts"),
        (["--source", "0", "--classes", "rock,lizard"], "unknown class 'lizard'"),
    ]:
        assert collect_gestures.main([*argv, "--out", str(tmp_path / "x")]) == 2
        assert message in capsys.readouterr().err


def test_frames_of_the_eye_cameras_topic_are_collected_and_bad_ones_dropped(tmp_path):
    import rclpy
    from rosutil import ros_context
    from rps_common.images import fill_image
    from rps_perception.topic_source import TopicSource
    from sensor_msgs.msg import Image

    from rps_common import topics

    assert collect_gestures.topic_of("topic") == topics.CAMERA_LEFT == collect_gestures.topic_of("topic: ")
    assert collect_gestures.topic_of("topic:/cam/x") == "/cam/x" and collect_gestures.topic_of("0") is None
    with ros_context() as (ctx, _):
        camera = rclpy.create_node("camera", context=ctx)
        pub = camera.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
        source = TopicSource(context=ctx)
        published = [0]

        class Feeding:  # publishes a frame (every third one broken) before each read of the topic
            finished = False

            def read(self):
                k = published[0] = published[0] + 1
                msg = fill_image(Image(), np.full((240, 320, 3), 2 * k, np.uint8))
                if k % 3 == 0:
                    msg.data = msg.data[:-7]  # truncated
                pub.publish(msg)
                return source.read()

        try:
            take = record_live(Feeding(), FrameWriter(tmp_path, "t"), ("paper",), frames=6, every=1)
        finally:
            source.close()
            camera.destroy_node()
    assert take.kept == {"paper": 6} and not take.stopped and source.dropped >= 1
    levels = _levels(tmp_path / "paper")
    assert levels == sorted(levels) and all(lv % 6 != 0 for lv in levels)  # no broken frame kept


def _bag(path: Path, levels: list[int | None], dt: float = 0.1) -> Path:
    """A closed session bag with one camera frame every ``dt`` s (grey ``level``; None: truncated)."""
    from rclpy.serialization import serialize_message
    from rps_common.images import fill_image
    from rps_session.bag_writer import BagRecorder
    from sensor_msgs.msg import Image
    from std_msgs.msg import String

    from rps_common import topics

    with BagRecorder(path) as bag:
        for i, level in enumerate(levels):
            msg = fill_image(Image(), np.full((240, 320, 3), level or 0, np.uint8))
            if level is None:
                msg.data = msg.data[:-5]
            bag.write(topics.CAMERA_LEFT, "sensor_msgs/msg/Image", 10**9 + int(i * dt * 1e9), serialize_message(msg))
            stamp = 10**9 + int(i * dt * 1e9)
            bag.write(topics.ANSWER, "std_msgs/msg/String", stamp + 1, serialize_message(String(data="i_win")))
    return path


def test_a_recorded_session_bag_is_labelled_by_time_and_its_bad_frames_skipped(tmp_path, capsys):
    from rps_perception.bag_source import BagSource, is_bag

    levels = [8 * i for i in range(30)]
    levels[16] = None  # a truncated frame in the rock range
    bag = _bag(tmp_path / "session", levels)
    assert is_bag(bag) and not is_bag(PHOTOS)
    rc = collect_gestures.main(["--source", str(bag), "--out", str(tmp_path / "mine"), "--prefix", "b",
                                "--segments", "none=0-0.5,rock=1.5-2.05", "--every", "1"])  # fmt: skip
    assert rc == 0
    assert _levels(tmp_path / "mine" / "none") == [0, 8, 16, 24, 32]
    assert _levels(tmp_path / "mine" / "rock") == [120, 136, 144, 152, 160]  # 1.6 s was truncated
    assert "1 frames could not be read" in capsys.readouterr().err
    source = BagSource(bag)
    assert source.read() is not None and source.time_s == 0.0 and source.read() is not None
    assert source.time_s == pytest.approx(0.1)
    source.close()
    with pytest.raises(collect_gestures.SourceError, match="has no /cam/other"):
        BagSource(bag, "/cam/other")
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "cut_0.mcap").write_bytes(b"\x89MCAP0\r\n")
    assert collect_gestures.main(["--source", str(cut), "--out", str(tmp_path / "x"), "--segments", "rock=0-1"]) == 2
    assert "no metadata.yaml" in capsys.readouterr().err
    assert collect_gestures.main(["--source", str(bag), "--out", str(tmp_path / "x")]) == 2  # no --segments
    assert "labelled by time" in capsys.readouterr().err


def test_a_take_is_checked_class_by_class_and_a_bad_model_stops_it_first(tmp_path, capsys):
    take = record_live(Counting(), FrameWriter(tmp_path, "t"), ("rock", "none"), frames=4, every=1)
    checked = collect.check_take(take, lambda rgb: "rock" if rgb[0, 0, 0] in (0, 1, 2) else "none")
    assert checked == {"rock": {"rock": 3, "none": 1}, "none": {"none": 4}}
    assert collect.check_lines(checked) == ["rock: 3 of 4 read right (read as none 1)", "none: 4 of 4 read right"]
    bad = tmp_path / "model.npz"
    bad.write_bytes(b"not a model")
    rc = collect_gestures.main(["--source", "0", "--out", str(tmp_path / "x"), "--model", str(bad)])
    assert rc == 2 and "model.npz" in capsys.readouterr().err and not (tmp_path / "x").exists()
