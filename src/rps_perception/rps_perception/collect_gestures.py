"""``rps-collect-gestures``: record the preliminary teaching phase from a webcam, a topic or a video.

    rps-collect-gestures --source 0 --out DIR [--classes rock,paper,scissors,none] [--frames 40]
                         [--every 3] [--countdown 3] [--no-enter] [--prefix NAME]
    rps-collect-gestures --source VIDEO --out DIR --segments none=0-2,rock=2.5-6,paper=7-11 [--fps F]
    rps-collect-gestures --source BAG --out DIR --segments ... [--bag-topic /icub/cam/left/image_raw]

Live (a device index or path, or ``topic``: the eye camera's ROS topic, ``topic:/a/b`` another;
ROS arguments go after ``--ros-args``): the classes in turn; each is announced (press Enter when ready,
on a terminal), counted down, and ``--frames`` frames are kept, one in every ``--every``.  By time
(a video file or a recorded session's bag, and ``--segments``, seconds from the first frame):
the frames shown within each class's time ranges are kept.
Frames are written as 320x240 PNGs to ``DIR/<class>/<prefix>_<n>.png``; a second take adds to
the first.  At the end the shipped model of ``--front-end`` (landmarks, the default, or skin)
reads the take's frames and says how many of each class it reads right (``--model``: another
model; ``--no-check``: not).  Then see why, and train a model that has seen your hand:

    rps-eval-gestures --data DIR --errors errors.png
    rps-train-elm --front-end landmarks --data DIR --beside-shipped --out my_model.npz
    ros2 run rps_perception gesture --ros-args -p model_path:=my_model.npz
"""

from __future__ import annotations

import sys
import time

from rps_common import cli, topics
from rps_perception.bag_source import BagSource, is_bag
from rps_perception.camera_source import ImageFolderSource, SourceError, open_source
from rps_perception.classifier import GestureClassifier, limit_blas_threads
from rps_perception.collect import (
    CLASSES,
    EVERY,
    FRAMES_PER_CLASS,
    PROMPTS,
    CollectError,
    FrameWriter,
    Take,
    check_lines,
    check_take,
    parse_classes,
    parse_segments,
    record_live,
    record_segments,
)
from rps_perception.elm import ModelFileError
from rps_perception.landmark_classifier import LandmarkClassifier
from rps_perception.landmark_models import LandmarkModelError

COUNTDOWN_S = 3.0  # seconds between "show ROCK" and the first frame kept: time to raise the hand
TOPIC_PREFIX = "topic"  # --source topic (the eye camera's ROS topic) or topic:/a/topic


def topic_of(spec: str) -> str | None:
    """The ROS topic a ``--source`` names (``topic`` or ``topic:/a/b``), or None for another source."""
    spec = spec.strip()
    if spec == TOPIC_PREFIX:
        return topics.CAMERA_LEFT
    if spec.startswith(TOPIC_PREFIX + ":"):
        return spec[len(TOPIC_PREFIX) + 1 :].strip() or topics.CAMERA_LEFT
    return None


def open_frames(spec: str, ros_args: list[str] | None = None, bag_topic: str = topics.CAMERA_LEFT):
    """A ROS image topic for ``topic`` / ``topic:/a/b`` (rclpy imported only then), a session bag's
    ``bag_topic`` for a rosbag2 directory, else :func:`camera_source.open_source` without looping."""
    topic = topic_of(spec)
    if topic is not None:
        from rps_perception.topic_source import TopicSource

        return TopicSource(topic, ros_args=ros_args)
    if is_bag(spec.strip()):
        return BagSource(spec.strip(), bag_topic)
    return open_source(spec, loop=False)


def _prompter(source, countdown: float, wait_enter: bool):
    """The live take's prompt: announce the class, wait for Enter if asked, then count down while
    reading (and dropping) frames, so that none kept is from before the hand was shown."""

    def prompt(label: str) -> None:
        print(f"\n{label}: {PROMPTS[label]}", flush=True)
        if wait_enter:
            input("  press Enter when ready ")
        end = time.monotonic() + countdown
        shown = None
        while (left := end - time.monotonic()) > 0:
            if shown != int(left) + 1:
                shown = int(left) + 1
                print(f"  {shown} ...", flush=True)
            if source.read() is None:
                time.sleep(0.01)
        print("  recording", flush=True)

    return prompt


class _Progress:
    """One line per class on a terminal, rewritten as frames are kept."""

    def __init__(self) -> None:
        self.label: str | None = None

    def __call__(self, label: str, kept: int, wanted: int) -> None:
        if self.label not in (None, label):
            print(flush=True)  # the last class's line stays
        self.label = label
        end = "\n" if wanted and kept == wanted else ""
        if end:
            self.label = None
        print(f"\r  {label}: {kept}" + (f"/{wanted}" if wanted else "") + " frames", end=end, flush=True)


def _report(take: Take, clf, model: str | None, front_end: str) -> None:
    print()
    for label, n in take.kept.items():
        print(f"{label}: {n} frames in {take.out / label}")
    if take.stopped:
        print(f"stopped early: {take.stopped}; the frames above are kept", file=sys.stderr)
    if clf is not None and take.paths:
        with limit_blas_threads():
            checked = check_take(take, lambda rgb: clf.classify(rgb).label)
        print(f"{'the shipped model' if model is None else model} reads this take's frames as:")
        for line in check_lines(checked):
            print("  " + line)
    print(f"{take.total} frames written. Next:")
    print(f"  rps-eval-gestures --front-end {front_end} --data {take.out} --errors errors.png"
          "  # how the shipped model reads them")  # fmt: skip
    if front_end == "landmarks":
        print(f"  rps-train-elm --front-end landmarks --data {take.out} --beside-shipped --out my_model.npz"
              "  # a model that has seen them")  # fmt: skip
    else:
        print(f"  rps-train-elm --data RENDERED --data {take.out} --out my_model.npz  # a model that has seen them")


def main(argv: list[str] | None = None) -> int:
    ap = cli.Parser(prog="rps-collect-gestures", description=__doc__.split("\n")[0])
    ap.add_argument("--source", required=True,
                    help="camera device index (0) or path (/dev/video0), 'topic' (the eye camera's ROS topic) "
                         "or topic:/an/image/topic; or, with --segments, a video file or a session bag")
    ap.add_argument("--out", required=True, type=cli.out_dir, help="image folder to write DIR/<class>/*.png to")
    ap.add_argument("--classes", default=",".join(CLASSES),
                    help="classes of a live take, in the order asked for (default rock,paper,scissors,none)")
    ap.add_argument("--frames", type=cli.integer(1, 100_000), default=FRAMES_PER_CLASS,
                    help=f"frames kept per class in a live take (default {FRAMES_PER_CLASS})")
    ap.add_argument("--every", type=cli.integer(1, 10_000), default=EVERY,
                    help=f"keep one frame in this many (default {EVERY}: at 30 Hz, 10 a second)")
    ap.add_argument("--countdown", type=cli.number(0, 3600), default=COUNTDOWN_S,
                    help=f"seconds counted down before each class's frames are kept (default {COUNTDOWN_S:g})")
    ap.add_argument("--no-enter", action="store_true",
                    help="do not wait for Enter before each class (the countdown only)")
    ap.add_argument("--segments", default=None,
                    help="label a video by time instead: class=start-end in seconds, comma-separated")
    ap.add_argument("--fps", type=cli.number(0, 1000, lo_open=True), default=None,
                    help="frames a second of the video (default: what the file says)")
    ap.add_argument("--bag-topic", default=topics.CAMERA_LEFT,
                    help=f"the image topic of a session bag given as --source (default {topics.CAMERA_LEFT})")
    ap.add_argument("--no-check", action="store_true",
                    help="do not read the take's frames with the model afterwards (how well it knows your hand)")
    ap.add_argument("--front-end", choices=("landmarks", "skin"), default="landmarks",
                    help="the reader the take is checked with afterwards (default landmarks, as for a camera)")
    ap.add_argument("--model", default=None,
                    help="model the frames are read with afterwards (default: the front end's shipped one)")
    ap.add_argument("--prefix", default=None,
                    help="file name stem of this take's frames (default take-<date>-<time>)")
    argv = sys.argv[1:] if argv is None else list(argv)
    ros_args = argv[argv.index("--ros-args"):] if "--ros-args" in argv else None  # for a topic source
    args = ap.parse_args(argv[: argv.index("--ros-args")] if ros_args else argv)
    prefix = args.prefix or time.strftime("take-%Y%m%d-%H%M%S")
    try:
        writer = FrameWriter(args.out, prefix)
        segments = parse_segments(args.segments) if args.segments is not None else None
        classes = parse_classes(args.classes)
        if args.countdown < 0:
            raise CollectError(f"--countdown must be >= 0, got {args.countdown}")
        clf = None  # loaded first: a bad model file stops the take before anyone shows a hand
        if not args.no_check:
            clf = (LandmarkClassifier(args.model) if args.front_end == "landmarks" else GestureClassifier(args.model))
        source = open_frames(args.source, ros_args, args.bag_topic)
    except (CollectError, SourceError, ModelFileError, LandmarkModelError, OSError) as exc:
        print(f"rps-collect-gestures: {exc}", file=sys.stderr)
        return 2
    try:
        if isinstance(source, ImageFolderSource):
            raise CollectError(f"{source.description}: photos are labelled by putting them in DIR/<class>/ "
                               "(rps-train-elm reads that folder as it is); --source takes a camera, a "
                               "topic, a video or a bag")  # fmt: skip
        if segments is not None:
            if source.is_device:
                raise CollectError("--segments labels a recording by time; a live camera takes --classes")
            fps = args.fps
            if fps is None and not isinstance(source, BagSource):  # a bag's frames carry their times
                fps = source.fps
                if not fps > 0:
                    raise CollectError(f"{source.description} does not say its frame rate: give --fps")
            take = record_segments(source, writer, segments, fps, args.every, _Progress())
            if isinstance(source, BagSource) and source.dropped:
                print(f"\n{source.dropped} frames could not be read and were skipped: "
                      + "; ".join(source.problems[:3]), file=sys.stderr)  # fmt: skip
        else:
            if not source.is_device:
                raise CollectError(f"{source.description}: a recording is labelled by time "
                                   "(--segments class=start-end,...)")
            wait_enter = sys.stdin.isatty() and not args.no_enter
            prompt = _prompter(source, args.countdown, wait_enter)
            take = record_live(source, writer, classes, args.frames, args.every, prompt, _Progress())
    except CollectError as exc:
        print(f"rps-collect-gestures: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ninterrupted: the {len(writer.written)} frames written so far are kept in {args.out}", file=sys.stderr)
        return 130
    finally:
        source.close()
    _report(take, clf, args.model, args.front_end)
    return 1 if take.stopped else 0


if __name__ == "__main__":
    sys.exit(main())
