"""A frame with what the classifier read drawn on it: the chosen region's box (or the hand's
skeleton, for the landmark front end) and a caption.

Used by ``rps-eval-gestures --errors`` (a contact sheet of misread frames) and by the gesture
node's ``debug_image`` topic (what the robot sees, live, for a person at a webcam).
"""

from __future__ import annotations

import cv2
import numpy as np

from rps_perception.classifier import GestureResult
from rps_perception.hand_landmarker import HAND_CONNECTIONS

BOX_COLOUR = (255, 255, 0)  # rgb: the chosen candidate's box
BONE_COLOUR = (0, 255, 0)  # rgb: the hand skeleton's bones
JOINT_COLOUR = (255, 0, 0)
CAPTION_HEIGHT = 18  # px: the black band the caption is written on, across the top


def caption(result: GestureResult, truth: str | None = None) -> str:
    """``label  +margin``, or ``truth -> label  +margin`` when the true class is known."""
    read = f"{result.label}  {result.margin:+.2f}" if np.isfinite(result.margin) else result.label
    return read if truth is None else f"{truth} -> {read}"


def annotated(frame: np.ndarray, result: GestureResult, text: str | None = None) -> np.ndarray:
    """A copy of the (H, W, 3) uint8 rgb ``frame`` with ``result``'s box and ``text`` (default:
    :func:`caption`) drawn on it."""
    tile = np.ascontiguousarray(frame).copy()
    hand = getattr(result, "hand", None)
    if hand is not None:
        points = [tuple(int(round(v)) for v in p[:2]) for p in hand.points]
        for a, b in HAND_CONNECTIONS:
            cv2.line(tile, points[a], points[b], BONE_COLOUR, 2, cv2.LINE_AA)
        for p in points:
            cv2.circle(tile, p, 2, JOINT_COLOUR, -1, cv2.LINE_AA)
    elif result.box is not None:
        x, y, w, h = result.box
        cv2.rectangle(tile, (x, y), (x + w - 1, y + h - 1), BOX_COLOUR, 2)
    cv2.rectangle(tile, (0, 0), (tile.shape[1] - 1, CAPTION_HEIGHT - 1), (0, 0, 0), -1)
    cv2.putText(tile, caption(result) if text is None else text, (3, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.42,
                (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
    return tile
