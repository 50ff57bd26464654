"""The preliminary teaching phase: frames of a person showing each move, kept as an image folder (no rclpy).

The paper's iCub learns the moves "in a preliminary phase" from examples of rock, paper and
scissors shown to it (section II.D).  This is that phase for a real person: frames from a webcam
or a recorded video are written to ``DIR/<class>/<stem>.png``, the image folder ``rps-train-elm``
reads (beside rendered frames: ``--data RENDERED --data DIR``) and ``rps-eval-gestures`` scores.

Two ways to label the frames:
- **live** (:func:`record_live`): the classes in turn; before each, the person is told which move
  to show (:class:`Prompt`), then ``frames`` frames are kept, one in every ``every`` (frames
  30 ms apart are nearly the same picture, and a varied set teaches more);
- **by time** (:func:`record_segments`): a recorded video and the time ranges in which each move
  is shown (:func:`parse_segments`, e.g. ``"none=0-2,rock=2.5-6,paper=7-11"``).

Nothing is lost: each frame is written to a temporary file and renamed, the numbering goes on
after the frames already in the folder (a second take adds to the first), and frames kept
before an interruption (Ctrl-C, a camera unplugged) stay on disk.
"""

from __future__ import annotations

import os
import re
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np
from rps_common.gesture_data import CLASSES

from rps_perception.dataset import read_rgb

FRAMES_PER_CLASS = 40  # kept per class in a live take: 4 classes x 40 is a minute's showing at
#   one frame in EVERY of 30 Hz, and ``rps-train-elm``'s 20 % held out is then 8 frames a class
EVERY = 3  # one frame in this many is kept: at 30 Hz, 10 a second, each a little different
MAX_EMPTY_READS = 300  # a live source that gives no frame this many times in a row (10 s at
#   30 Hz) has stopped: the take ends there, keeping what it has
PROMPTS = {
    "rock": "show ROCK (a fist)",
    "paper": "show PAPER (an open hand)",
    "scissors": "show SCISSORS (two fingers out)",
    "none": "show NO HAND (drop your hand or step aside)",
}


class CollectError(ValueError):
    """A take that cannot be made as asked; the message says what was wrong."""


class FrameSource(Protocol):
    """What a take reads from: ``camera_source.CaptureSource``, ``topic_source.TopicSource`` or
    ``bag_source.BagSource``."""

    finished: bool

    def read(self) -> np.ndarray | None: ...


@dataclass(frozen=True)
class Segment:
    """A time range of a video in which one class is shown."""

    label: str
    start_s: float
    end_s: float

    def holds(self, t: float) -> bool:
        return self.start_s <= t < self.end_s


@dataclass
class Take:
    """What a take wrote: frames kept per class, and why it ended early (empty if it did not)."""

    out: Path
    kept: dict[str, int] = field(default_factory=dict)
    paths: list[Path] = field(default_factory=list)
    stopped: str = ""

    @property
    def total(self) -> int:
        return sum(self.kept.values())


def parse_classes(spec: str) -> tuple[str, ...]:
    """``"rock,paper"`` as a tuple of known, distinct classes; CollectError names a bad one."""
    names = tuple(s.strip() for s in spec.split(",") if s.strip())
    if not names:
        raise CollectError("no classes given: name some of " + ", ".join(CLASSES))
    for name in names:
        if name not in CLASSES:
            raise CollectError(f"unknown class {name!r}: the classes are " + ", ".join(CLASSES))
    if len(set(names)) != len(names):
        raise CollectError(f"a class is named twice in {spec!r}")
    return names


_SEGMENT = re.compile(r"^\s*([a-z]+)\s*=\s*([0-9.]+)\s*-\s*([0-9.]+)\s*$")


def parse_segments(spec: str) -> list[Segment]:
    """``"rock=2-6.5,paper=8-12"`` (class=start-end, seconds) as segments in time order.

    CollectError for an unknown class, a range that is empty or reversed, or ranges that overlap
    (a frame would have two labels)."""
    out = []
    for part in filter(str.strip, spec.split(",")):
        m = _SEGMENT.match(part)
        if m is None:
            raise CollectError(f"segment {part.strip()!r} is not class=start-end (seconds, e.g. rock=2-6.5)")
        label, start, end = m.group(1), _seconds(m.group(2), part), _seconds(m.group(3), part)
        parse_classes(label)
        if end <= start:
            raise CollectError(f"segment {part.strip()!r} ends before it starts")
        out.append(Segment(label, start, end))
    if not out:
        raise CollectError("no segments given (class=start-end, e.g. none=0-2,rock=2.5-6)")
    out.sort(key=lambda s: s.start_s)
    for a, b in zip(out, out[1:], strict=False):
        if b.start_s < a.end_s:
            raise CollectError(f"segments {_named(a)} and {_named(b)} overlap")
    return out


def _named(s: Segment) -> str:
    return f"{s.label}={s.start_s:g}-{s.end_s:g}"


def _seconds(text: str, part: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise CollectError(f"segment {part.strip()!r}: {text!r} is not a number of seconds") from None


def next_index(folder: Path, prefix: str) -> int:
    """The number after the highest ``<prefix>_<n>.png`` already in ``folder`` (0 if none)."""
    pattern = re.compile(re.escape(prefix) + r"_(\d+)\.png$")
    found = [int(m.group(1)) for p in folder.glob(f"{prefix}_*.png") if (m := pattern.match(p.name))]
    return max(found, default=-1) + 1


class FrameWriter:
    """Writes rgb8 frames as ``out/<class>/<prefix>_<n>.png``, each whole or not at all."""

    def __init__(self, out: str | Path, prefix: str) -> None:
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", prefix):
            raise CollectError(f"prefix {prefix!r}: use letters, digits, '.', '_' and '-' only")
        self.out, self.prefix = Path(out), prefix
        self.written: list[Path] = []  # every frame written, in order
        self._next: dict[str, int] = {}

    def write(self, label: str, frame: np.ndarray) -> Path:
        folder = self.out / label
        if label not in self._next:
            folder.mkdir(parents=True, exist_ok=True)
            self._next[label] = next_index(folder, self.prefix)
        path = folder / f"{self.prefix}_{self._next[label]:05d}.png"
        ok, png = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(frame), cv2.COLOR_RGB2BGR))
        if not ok:
            raise CollectError(f"could not encode a {frame.shape} {frame.dtype} frame as PNG")
        tmp = path.with_name("." + path.name + ".part")  # not an image suffix: a file left by a crash
        tmp.write_bytes(png.tobytes())  # is never read as a frame
        os.replace(tmp, path)
        self._next[label] += 1
        self.written.append(path)
        return path


Prompt = Callable[[str], None]  # told a class before its frames are kept; returns when the
#   person is ready (the command line waits for Enter, or counts down)
Progress = Callable[[str, int, int], None]  # (class, kept, wanted) after each kept frame


def record_live(source: FrameSource, writer: FrameWriter, classes: Iterable[str] = CLASSES,
                frames: int = FRAMES_PER_CLASS, every: int = EVERY, prompt: Prompt | None = None,
                progress: Progress | None = None) -> Take:  # fmt: skip
    """A live take: for each class, ``prompt(class)``, then ``frames`` frames kept, one in every
    ``every``.  It ends early, keeping what it wrote, when the source finishes or gives no frame
    MAX_EMPTY_READS times in a row (``Take.stopped`` says so)."""
    if frames < 1 or every < 1:
        raise CollectError(f"frames and every must be at least 1, got {frames} and {every}")
    take = Take(writer.out)
    for label in classes:
        take.kept[label] = 0
        if prompt is not None:
            prompt(label)
        seen = empty = 0
        while take.kept[label] < frames:
            frame = source.read()
            if frame is None:
                empty += 1
                if source.finished or empty >= MAX_EMPTY_READS:
                    take.stopped = _ended(source, label, take.kept[label], frames)
                    return take
                continue
            empty = 0
            seen += 1
            if (seen - 1) % every:
                continue
            take.paths.append(writer.write(label, frame))
            take.kept[label] += 1
            if progress is not None:
                progress(label, take.kept[label], frames)
    return take


def _ended(source: FrameSource, label: str, kept: int, wanted: int) -> str:
    why = "the source ended" if source.finished else f"no frame came in {MAX_EMPTY_READS} reads"
    return f"{why} during {label} ({kept} of {wanted} frames kept)"


def record_segments(source: FrameSource, writer: FrameWriter, segments: list[Segment], fps: float | None,
                    every: int = EVERY, progress: Progress | None = None) -> Take:  # fmt: skip
    """A take by time: frame ``i`` of a video (at ``fps``) is shown at ``i / fps`` s, a bag's frame
    at its own ``source.time_s`` (``fps`` None), and goes to the segment that holds that time; one
    frame in every ``every`` of each segment is kept, frames outside every segment are not.  Reads
    until the last segment ends or the video does."""
    if fps is not None and not fps > 0:
        raise CollectError(f"frames a second must be above 0, got {fps}: give --fps")
    if fps is None and not hasattr(source, "time_s"):
        raise CollectError("a source without frame times needs its frames a second (--fps)")
    if every < 1:
        raise CollectError(f"every must be at least 1, got {every}")
    take = Take(writer.out, {s.label: 0 for s in segments})
    seen = dict.fromkeys(range(len(segments)), 0)
    end = max(s.end_s for s in segments)
    index = empty = 0
    while fps is None or index / fps < end:  # a video's next frame time is known ahead, a bag's is read
        frame = source.read()
        if frame is None:
            empty += 1
            if source.finished or empty >= MAX_EMPTY_READS:
                last = index / fps if fps is not None else (source.time_s or 0.0)
                take.stopped = f"the recording ended at {last:.2f} s, before the last segment's end ({end:g} s)"
                break
            continue
        empty = 0
        t = index / fps if fps is not None else float(source.time_s)
        index += 1
        if t >= end:
            break
        k = next((k for k, s in enumerate(segments) if s.holds(t)), None)
        if k is None:
            continue
        seen[k] += 1
        if (seen[k] - 1) % every:
            continue
        label = segments[k].label
        take.paths.append(writer.write(label, frame))
        take.kept[label] += 1
        if progress is not None:
            progress(label, take.kept[label], 0)
    return take


def check_take(take: Take, classify: Callable[[np.ndarray], str]) -> dict[str, Counter]:
    """How ``classify`` (frame -> class, e.g. the shipped model's) reads each class's frames of a
    take: for each class, a count of the classes its frames were read as."""
    out: dict[str, Counter] = {label: Counter() for label in take.kept}
    for path in take.paths:
        out[path.parent.name][classify(read_rgb(path))] += 1
    return out


def check_lines(checked: dict[str, Counter]) -> list[str]:
    """One line per class: how many of its frames were read right, and what the rest were read as."""
    lines = []
    for label, seen in checked.items():
        n = sum(seen.values())
        if n == 0:
            continue
        others = ", ".join(f"{c} {k}" for c, k in seen.most_common() if c != label)
        lines.append(f"{label}: {seen[label]} of {n} read right" + (f" (read as {others})" if others else ""))
    return lines
