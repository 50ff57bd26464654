"""Image-folder data sets: ``DIR/{rock,paper,scissors,none}/*`` of any size and usual format."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from types import ModuleType

import cv2
import numpy as np
from rps_common.gesture_data import CLASSES, mask_path
from rps_common.images import CAMERA_HEIGHT, CAMERA_WIDTH

HEIF_SUFFIXES = {".heic", ".heif"}  # what phones (iPhones by default) save photos as: read through
#   pillow-heif (libheif), which OpenCV cannot do
IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm"} | HEIF_SUFFIXES


class DatasetError(ValueError):
    """A folder that is not a usable gesture data set; the message says why."""


def list_images(root: str | Path) -> list[tuple[Path, str]]:
    """(path, class) of every image under ``root/<class>/`` for the classes found, sorted."""
    root = Path(root)
    if not root.is_dir():
        raise DatasetError(f"{root}: not a directory")
    items = []
    for cls in CLASSES:
        folder = root / cls
        if folder.is_dir():
            items += [(p, cls) for p in sorted(folder.rglob("*")) if p.suffix.lower() in IMAGE_SUFFIXES]
    if not items:
        raise DatasetError(f"{root}: no images in any of {', '.join(c + '/' for c in CLASSES)}")
    return items


def fit_to_camera(rgb: np.ndarray, width: int = CAMERA_WIDTH, height: int = CAMERA_HEIGHT) -> np.ndarray:
    """Scale an image to fit ``width`` x ``height`` without distortion, centred, edges replicated.

    Replicating the border (instead of black bars) keeps the padding out of the skin mask and
    does not cut a forearm that leaves the frame.
    """
    h, w = rgb.shape[:2]
    if (w, h) == (width, height):
        return rgb
    s = min(width / w, height / h)
    nw, nh = max(1, round(w * s)), max(1, round(h * s))
    small = cv2.resize(rgb, (nw, nh), interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
    return _centred(small, width, height)


def _centred(small: np.ndarray, width: int, height: int) -> np.ndarray:
    """``small`` in the middle of a ``width`` x ``height`` frame, its edges replicated out to it."""
    nh, nw = small.shape[:2]
    top, left = (height - nh) // 2, (width - nw) // 2
    return cv2.copyMakeBorder(small, top, height - nh - top, left, width - nw - left, cv2.BORDER_REPLICATE)


def farther(rgb: np.ndarray, scale: float) -> np.ndarray:
    """A camera frame as if taken from farther away: shrunk by ``scale`` (<= 1) about its centre,
    its edges replicated out to its size again (as :func:`fit_to_camera` pads)."""
    if not 0.0 < scale <= 1.0:
        raise ValueError(f"scale must be in (0, 1], got {scale}")
    h, w = rgb.shape[:2]
    small = cv2.resize(rgb, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA) if scale < 1 else rgb
    return _centred(small, w, h)


def dimmer(rgb: np.ndarray, factor: float) -> np.ndarray:
    """A uint8 frame as if taken in dimmer light: every channel scaled by ``factor`` (in (0, 1]),
    rounded (a camera's exposure, not its white balance)."""
    if not 0.0 < factor <= 1.0:
        raise ValueError(f"factor must be in (0, 1], got {factor}")
    return rgb.copy() if factor == 1.0 else cv2.convertScaleAbs(rgb, alpha=factor)


CASTS = {  # white balances (gains of R, G, B): a camera's colour cast under other light
    "neutral": (1.0, 1.0, 1.0),
    "cool": (0.85, 1.0, 1.2),  # daylight through a window, a cool LED
    "cooler": (0.75, 0.95, 1.3),
    "warm": (1.15, 1.0, 0.8),  # tungsten
    "green": (0.9, 1.15, 0.9),  # fluorescent tubes
    "magenta": (1.1, 0.85, 1.1),  # a camera's overcorrection of them
}


def tinted(rgb: np.ndarray, gains: tuple[float, float, float]) -> np.ndarray:
    """A uint8 frame under another white balance: its R, G and B scaled by ``gains`` (CASTS holds
    some), rounded and clipped to 0..255."""
    if tuple(gains) == (1.0, 1.0, 1.0):
        return rgb.copy()
    return np.clip(rgb.astype(np.float32) * np.float32(gains), 0, 255).round().astype(np.uint8)


def read_hand_mask(image: str | Path, label: str) -> np.ndarray | None:
    """The hand mask of ``image`` (``DIR/masks/<label>/<stem>.png``, as ``rps-render-hands --masks``
    writes it) fitted to the camera like the image, as booleans; None if it has none."""
    path = mask_path(image, label)
    if label == "none" or not path.is_file():
        return None
    return fit_to_camera(np.ascontiguousarray(read_rgb(path)[:, :, 0])) > 127  # a grey PNG: equal channels


def read_rgb(path: str | Path) -> np.ndarray:
    """Read an image file as rgb8 (grey and alpha converted, turned upright by its EXIF or HEIF
    orientation); ``DatasetError`` if unreadable."""
    if Path(path).suffix.lower() in HEIF_SUFFIXES:
        return _read_heif(path)
    data = np.fromfile(str(path), dtype=np.uint8)
    img = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if img is None:
        raise DatasetError(f"{path}: not a readable image")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _read_heif(path: str | Path) -> np.ndarray:
    """A HEIC / HEIF photo as rgb8, upright (libheif applies the file's rotation and mirroring)."""
    try:
        import pillow_heif
        from PIL import Image, ImageOps
    except ImportError:
        raise DatasetError(f"{path}: reading HEIC / HEIF photos needs pillow-heif "
                           "(pip install pillow-heif, or convert them to JPEG)") from None  # fmt: skip
    _register_heif(pillow_heif)
    try:
        with Image.open(path) as img:
            return np.asarray(ImageOps.exif_transpose(img).convert("RGB")).copy()
    except (OSError, ValueError, SyntaxError) as exc:  # PIL's ways of saying a file is not an image
        raise DatasetError(f"{path}: not a readable image ({exc})") from None


@cache
def _register_heif(pillow_heif: ModuleType) -> None:
    """Teach PIL to open HEIC / HEIF files, once a process (not once a photo)."""
    pillow_heif.register_heif_opener()
