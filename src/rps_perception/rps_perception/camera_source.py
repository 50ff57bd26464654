"""Frames for ``/icub/cam/left`` from a real camera, a video file or a folder of photos (no rclpy).

A person at a webcam takes the simulated tutor's place: :func:`open_source` opens a V4L2 device
(``"0"``, ``"/dev/video0"``), a video file, or a folder of photos shown one after another (each
held for a while, with a blank frame between them, as a tutor shows a move and drops the hand).
Every frame comes out as the eye camera's 320x240 rgb8, fitted without distortion
(:func:`rps_perception.dataset.fit_to_camera`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from rps_perception.dataset import IMAGE_SUFFIXES, DatasetError, fit_to_camera, read_rgb

BLANK_GREY = 128  # the frame between two photos: grey (Cr = Cb = 128) is outside every skin box,
#   so the gesture node sees no hand there and ends the showing
REOPEN_AFTER_FAILURES = 30  # consecutive failed reads (1 s at 30 Hz) after which a device is
#   closed and opened again: a webcam unplugged and plugged back in comes back by itself

VideoCaptureFactory = Callable[[Any], Any]  # cv2.VideoCapture, or a stand-in in tests


class SourceError(RuntimeError):
    """A source that cannot be opened; the message says which and why."""


def camera_frame(image: np.ndarray, bgr: bool = True) -> np.ndarray:
    """A decoded image (grey, BGR or BGRA as OpenCV gives them, or RGB with ``bgr=False``) as a
    320x240 rgb8 frame; ``SourceError`` for anything that is not an 8-bit image."""
    img = np.asarray(image)
    if img.dtype != np.uint8 or img.ndim not in (2, 3) or img.size == 0:
        raise SourceError(f"not an 8-bit image: dtype {img.dtype}, shape {img.shape}")
    if img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2RGB)
    elif img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2RGB if bgr else cv2.COLOR_RGBA2RGB)
    elif img.shape[2] == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2RGB) if bgr else img
    else:
        raise SourceError(f"an image of {img.shape[2]} channels")
    return np.ascontiguousarray(fit_to_camera(img))


class CaptureSource:
    """A camera device or a video file read through OpenCV's VideoCapture.

    ``read`` gives the next frame, or None: a device that gave no frame this time (it is
    reopened after REOPEN_AFTER_FAILURES failures in a row), or a file at its end (it starts
    again with ``loop``, else ``finished`` is set).
    """

    def __init__(self, target: int | str, is_device: bool, loop: bool = True,
                 capture: VideoCaptureFactory | None = None) -> None:  # fmt: skip
        self.target, self.is_device, self.loop = target, is_device, loop
        self.description = f"camera {target}" if is_device else f"video {target}"
        self._capture = capture or cv2.VideoCapture  # looked up now: a stand-in set on cv2 is taken
        self.finished = False
        self.frames = 0  # frames given so far
        self.failures = 0  # failed reads in a row
        self.reopened = 0
        self._cap = self._open()
        if not self._cap.isOpened():
            self._cap.release()
            raise SourceError(f"cannot open {self.description} (OpenCV's VideoCapture could not open it)")

    def _open(self) -> Any:
        return self._capture(self.target)

    @property
    def fps(self) -> float:
        """Frames a second as the device or file states it (0.0 when it does not say)."""
        value = float(self._cap.get(cv2.CAP_PROP_FPS) or 0.0)
        return value if np.isfinite(value) and value > 0 else 0.0

    def read(self) -> np.ndarray | None:
        """The next 320x240 rgb8 frame, or None (see the class)."""
        if self.finished:
            return None
        ok, image = self._cap.read()
        if ok and image is not None:
            self.failures = 0
            self.frames += 1
            return camera_frame(image)
        self.failures += 1
        if self.is_device:
            if self.failures >= REOPEN_AFTER_FAILURES:
                self._cap.release()
                self._cap = self._open()
                self.reopened += 1
                self.failures = 0
            return None
        if self.loop and self.frames > 0 and self.failures == 1:  # at the end: from the start again
            self._cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
            return self.read()
        self.finished = True  # at the end, or a file that gives no frame at all
        return None

    def close(self) -> None:
        self._cap.release()


class ImageFolderSource:
    """Every image under a folder (sorted, sub-folders too), or one image file, each shown for
    ``hold_frames`` frames, then ``gap_frames`` blank frames; again from the first with ``loop``.

    Every photo is read and fitted once, when the folder is opened (230 KB a photo at 320x240), so
    that a large phone photo's decoding (100 ms or more) never stalls the frame rate; unreadable
    files are left out then, and listed in ``skipped``.
    """

    def __init__(self, folder: str | Path, hold_frames: int, gap_frames: int, loop: bool = True) -> None:
        if hold_frames < 1 or gap_frames < 0:
            raise SourceError(f"hold_frames must be >= 1 and gap_frames >= 0, got {hold_frames} and {gap_frames}")
        root = Path(folder)
        self.description = f"photo {root}" if root.is_file() else f"photos in {root}"
        self.hold_frames, self.gap_frames, self.loop = hold_frames, gap_frames, loop
        self.paths: list[Path] = []
        self.skipped: list[str] = []  # "path: why" of each file left out
        self._frames: list[np.ndarray] = []
        found = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        for path in (p for p in found if p.suffix.lower() in IMAGE_SUFFIXES):
            try:
                self._frames.append(camera_frame(read_rgb(path), bgr=False))
            except (DatasetError, SourceError) as exc:
                self.skipped.append(str(exc) if str(path) in str(exc) else f"{path}: {exc}")
                continue
            self.paths.append(path)
        if not self._frames:
            extra = f" ({len(self.skipped)} unreadable)" if self.skipped else ""
            raise SourceError(f"no readable images in {root}{extra}")
        self._blank = np.full_like(self._frames[0], BLANK_GREY)
        self.finished = False
        self.frames = 0

    @property
    def period(self) -> int:
        """Frames from one photo's first frame to the next photo's."""
        return self.hold_frames + self.gap_frames

    def showing(self, frame: int | None = None) -> Path | None:
        """The photo shown at frame number ``frame`` (default: the last frame given), None in a gap."""
        k = (self.frames - 1) if frame is None else frame
        i, within = divmod(k, self.period)
        return self.paths[i % len(self.paths)] if k >= 0 and within < self.hold_frames else None

    def read(self) -> np.ndarray | None:
        """The next frame, or None once every photo was shown (without ``loop``)."""
        if self.finished:
            return None
        i, within = divmod(self.frames, self.period)
        if i >= len(self._frames) and not self.loop:
            self.finished = True
            return None
        self.frames += 1
        return self._frames[i % len(self._frames)] if within < self.hold_frames else self._blank

    def close(self) -> None:
        pass


def open_source(spec: str, *, loop: bool = True, hold_frames: int = 45, gap_frames: int = 30,
                capture: VideoCaptureFactory | None = None) -> CaptureSource | ImageFolderSource:  # fmt: skip
    """Open ``spec``: a device index (``"0"``) or device path (``/dev/video0``), a folder of
    photos or one photo, or a video file.  ``SourceError`` says why one cannot be opened."""
    spec = spec.strip()
    if not spec:
        raise SourceError("empty source: give a device index (0), a device path, a video file or a folder")
    if spec.isdigit():
        return CaptureSource(int(spec), True, loop, capture)
    path = Path(spec).expanduser()
    if spec.startswith("/dev/"):
        if not path.exists():
            raise SourceError(f"no camera device {spec}")
        return CaptureSource(str(path), True, loop, capture)
    if path.is_dir() or (path.is_file() and path.suffix.lower() in IMAGE_SUFFIXES):
        return ImageFolderSource(path, hold_frames, gap_frames, loop)
    if path.is_file():
        return CaptureSource(str(path), False, loop, capture)
    raise SourceError(f"no such device, file or folder: {spec}")
