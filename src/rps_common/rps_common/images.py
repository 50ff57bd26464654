"""sensor_msgs/Image <-> numpy, with the checks a camera topic needs.

Pure Python: the message is duck-typed (``height``, ``width``, ``encoding``, ``step``,
``is_bigendian``, ``data``), so this module works without rclpy and is the one place where
frames are validated.  Following DESIGN.md, ``data`` is filled with ``bytes``, never an
ndarray (assigning bytes is about 100x faster in rclpy).
"""

from __future__ import annotations

from typing import Any

import numpy as np

CAMERA_WIDTH = 320  # the iCub eye camera, as on /icub/cam/left
CAMERA_HEIGHT = 240
CAMERA_ENCODING = "rgb8"

# encoding -> (channels, numpy dtype of one channel)
ENCODINGS: dict[str, tuple[int, str]] = {
    "rgb8": (3, "u1"),
    "bgr8": (3, "u1"),
    "rgba8": (4, "u1"),
    "bgra8": (4, "u1"),
    "mono8": (1, "u1"),
}


class ImageFormatError(ValueError):
    """A frame that cannot be read as an image; the message says what was wrong."""


def image_to_array(
    msg: Any, expect_size: tuple[int, int] | None = None, expect_encoding: str | None = None
) -> np.ndarray:
    """Decode an Image message into an (H, W, C) uint8 array (a copy, C-contiguous).

    ``expect_size`` = (width, height) and ``expect_encoding`` reject frames that do not match.
    Raises :class:`ImageFormatError` naming the problem (encoding, size, step, data length).
    """
    encoding = str(getattr(msg, "encoding", ""))
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if encoding not in ENCODINGS:
        raise ImageFormatError(f"unsupported encoding {encoding!r} (supported: {', '.join(ENCODINGS)})")
    if expect_encoding is not None and encoding != expect_encoding:
        raise ImageFormatError(f"encoding {encoding!r}, expected {expect_encoding!r}")
    if height <= 0 or width <= 0:
        raise ImageFormatError(f"empty image {width}x{height}")
    if expect_size is not None and (width, height) != tuple(expect_size):
        raise ImageFormatError(f"size {width}x{height}, expected {expect_size[0]}x{expect_size[1]}")
    channels, _ = ENCODINGS[encoding]
    row_bytes = width * channels
    if step < row_bytes:
        raise ImageFormatError(f"step {step} shorter than a row of {row_bytes} bytes ({width} px x {channels})")
    data = msg.data
    buf = data if isinstance(data, (bytes, bytearray, memoryview)) else bytes(data)
    if len(buf) != step * height:
        raise ImageFormatError(f"data has {len(buf)} bytes, expected step x height = {step * height} (truncated?)")
    rows = np.frombuffer(buf, dtype=np.uint8).reshape(height, step)
    return np.ascontiguousarray(rows[:, :row_bytes].reshape(height, width, channels))


def array_to_rgb(arr: np.ndarray, encoding: str) -> np.ndarray:
    """Convert an (H, W, C) array of ``encoding`` to rgb8."""
    if encoding == "rgb8":
        return arr
    if encoding == "bgr8":
        return arr[:, :, ::-1].copy()
    if encoding == "rgba8":
        return arr[:, :, :3].copy()
    if encoding == "bgra8":
        return arr[:, :, 2::-1].copy()
    if encoding == "mono8":
        return np.repeat(arr, 3, axis=2)
    raise ImageFormatError(f"unsupported encoding {encoding!r}")


COLOUR_ENCODINGS = ("rgb8", "bgr8", "rgba8", "bgra8")  # what a skin filter can read (not mono8)


def colour_frame(msg: Any, expect_size: tuple[int, int] | None = None) -> np.ndarray:
    """An Image message of a colour encoding as an (H, W, 3) rgb8 array; :class:`ImageFormatError`
    naming the problem otherwise (a grey or unknown encoding, or see :func:`image_to_array`)."""
    encoding = str(getattr(msg, "encoding", ""))
    if encoding not in COLOUR_ENCODINGS:
        raise ImageFormatError(f"encoding {encoding!r}, expected one of {', '.join(COLOUR_ENCODINGS)}")
    return array_to_rgb(image_to_array(msg, expect_size=expect_size), encoding)


def fill_image(msg: Any, rgb: np.ndarray, encoding: str = CAMERA_ENCODING) -> Any:
    """Fill an Image message from an (H, W, 3) uint8 rgb array; returns ``msg``."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ImageFormatError(f"expected an (H, W, 3) uint8 array, got {rgb.shape} {rgb.dtype}")
    if encoding == "bgr8":
        rgb = rgb[:, :, ::-1]
    elif encoding != "rgb8":
        raise ImageFormatError(f"fill_image writes rgb8 or bgr8, not {encoding!r}")
    msg.height, msg.width = int(rgb.shape[0]), int(rgb.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = int(rgb.shape[1] * 3)
    msg.data = np.ascontiguousarray(rgb).tobytes()
    return msg


JPEG_QUALITY = 90  # of recorded camera frames: a 320x240 hand frame is about 15 KB, and the
#   landmark front end reads a quality-90 frame as it reads the raw one
COMPRESSED_FORMAT = "rgb8; jpeg compressed bgr8"  # what image_transport's compressed plugin writes


def encode_jpeg(rgb: np.ndarray, quality: int = JPEG_QUALITY) -> bytes:
    """The JPEG of an (H, W, 3) uint8 rgb array; :class:`ImageFormatError` if it cannot be made."""
    import cv2

    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ImageFormatError(f"expected an (H, W, 3) uint8 array, got {rgb.shape} {rgb.dtype}")
    ok, jpeg = cv2.imencode(".jpg", np.ascontiguousarray(rgb[:, :, ::-1]), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise ImageFormatError("OpenCV could not encode the frame as JPEG")
    return jpeg.tobytes()


def decode_image(data: bytes | bytearray | memoryview) -> np.ndarray:
    """An encoded image (JPEG, PNG) as an (H, W, 3) rgb8 array; :class:`ImageFormatError` naming
    the problem for data that is not one."""
    import cv2

    buf = np.frombuffer(data, np.uint8)
    if buf.size == 0:
        raise ImageFormatError("no data")
    bgr = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    if bgr is None:
        raise ImageFormatError(f"{buf.size} bytes that are not a JPEG or PNG image")
    return np.ascontiguousarray(bgr[:, :, ::-1])


def fill_compressed(msg: Any, rgb: np.ndarray, quality: int = JPEG_QUALITY) -> Any:
    """Fill a CompressedImage message with the JPEG of an (H, W, 3) uint8 rgb array; returns ``msg``."""
    msg.format = COMPRESSED_FORMAT
    msg.data = encode_jpeg(rgb, quality)
    return msg


def compressed_to_rgb(msg: Any) -> np.ndarray:
    """A CompressedImage (JPEG or PNG) as an (H, W, 3) rgb8 array; :class:`ImageFormatError` naming
    the problem for data that is not an image."""
    fmt = str(getattr(msg, "format", ""))
    data = msg.data
    try:
        return decode_image(data if isinstance(data, (bytes, bytearray, memoryview)) else bytes(data))
    except ImageFormatError as exc:
        raise ImageFormatError(f"compressed frame ({fmt!r}): {exc}") from None
