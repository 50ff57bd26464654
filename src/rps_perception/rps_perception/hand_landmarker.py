"""21 hand landmarks per frame, as MediaPipe's ``hand_landmark_tracking_cpu.pbtxt`` does it.

Photos: palm detection (:mod:`rps_perception.palm_detection`), then the landmark model on the
rotated region around each palm.  Video (``track=True``): the next frame's region comes from
this frame's landmarks (HandLandmarkLandmarksToRoi), and the palm detector runs again only when
the hand is lost (its presence score falls under ``min_presence``).  Unlike the legacy solution,
which runs the palm detector on every frame that has fewer than ``max_num_hands`` hands, only
the one hand that plays is tracked: that is what keeps a tracked frame at one model call.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from rps_perception.landmark_models import LANDMARK_MODEL, PALM_MODEL, TfliteModel, load_shipped
from rps_perception.palm_detection import (
    MIN_PALM_SCORE,
    HandRegion,
    as_unit_float,
    detect_palms,
    palm_region,
    rotation_of,
    transform_region,
)

LANDMARK_INPUT = 224  # HandLandmarkCpu's ImageToTensorCalculator output size
MIN_PRESENCE = 0.5  # ThresholdingCalculator on the hand flag (and min_tracking_confidence)
# HandLandmarkLandmarksToRoi: HandLandmarksToRectCalculator on this subset of the 21 points,
# then RectTransformationCalculator
ROI_POINTS = (0, 1, 2, 3, 5, 6, 9, 10, 13, 14, 17, 18)
INDEX_PIP, MIDDLE_PIP, RING_PIP = 6, 10, 14
TRACK_ROI_SCALE = 2.0
TRACK_ROI_SHIFT_Y = -0.1
HAND_CONNECTIONS = ((0, 1), (1, 2), (2, 3), (3, 4), (0, 5), (5, 6), (6, 7), (7, 8), (5, 9), (9, 10), (10, 11),
                    (11, 12), (9, 13), (13, 14), (14, 15), (15, 16), (13, 17), (0, 17), (17, 18), (18, 19),
                    (19, 20))  # the skeleton's bones, as drawn  # fmt: skip
MIN_REGION = 8.0  # px: a region smaller than this cannot hold a readable hand
MAX_PALMS_READ = 4  # palms read, best first, until max_hands hands are found: a palm the landmark
#   model finds no hand in (presence 0 on a MediaPipe gesture photo) must not take a real one's place


@dataclass
class Hand:
    """One hand's landmarks in frame pixels."""

    points: np.ndarray  # (21, 3): x, y in frame pixels, z in the same pixel scale (wrist-relative depth)
    presence: float  # the landmark model's hand flag, 0..1
    handedness: float  # the model's score that this is a right hand (as the camera sees it)
    region: HandRegion  # where the model looked

    @property
    def box(self) -> tuple[int, int, int, int]:
        """(x, y, w, h) of the points' bounding box, in whole pixels."""
        lo = np.floor(self.points[:, :2].min(0)).astype(int)
        hi = np.ceil(self.points[:, :2].max(0)).astype(int)
        return int(lo[0]), int(lo[1]), int(hi[0] - lo[0]), int(hi[1] - lo[1])


def region_matrix(region: HandRegion, size: int = LANDMARK_INPUT) -> np.ndarray:
    """The 2x3 affine map from crop pixels (0..size) to frame pixels of ``region``: the crop's
    y axis points from the fingers to the wrist, whatever the hand's angle in the frame."""
    c, s = np.cos(region.rotation), np.sin(region.rotation)
    k = region.size / size
    # frame = centre + k * (R @ (crop - size / 2)), R's columns the crop axes in the frame
    rot = np.array([[c, -s], [s, c]]) * k
    return np.hstack([rot, (np.array([region.cx, region.cy]) - rot @ np.array([size / 2, size / 2]))[:, None]])


def crop_region(rgb: np.ndarray, region: HandRegion, size: int = LANDMARK_INPUT) -> np.ndarray:
    """ImageToTensorCalculator with a rotated ROI: the (1, size, size, 3) float32 [0, 1] crop
    (border replicated, that calculator's default) of a uint8 or float32 [0, 1] frame."""
    to_crop = cv2.invertAffineTransform(region_matrix(region, size))
    crop = cv2.warpAffine(as_unit_float(rgb), to_crop, (size, size), flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
    return crop[None]


def project_landmarks(raw: np.ndarray, region: HandRegion, size: int = LANDMARK_INPUT) -> np.ndarray:
    """TensorsToLandmarksCalculator + LandmarkProjectionCalculator: the model's 63 values (x, y, z
    in crop pixels) as (21, 3) frame pixels; z scaled as x and y are."""
    pts = np.asarray(raw, dtype=np.float64).reshape(21, 3)
    m = region_matrix(region, size)
    xy = pts[:, :2] @ m[:, :2].T + m[:, 2]
    z = pts[:, 2] * (region.size / size)
    return np.column_stack([xy, z])


def landmarks_region(points: np.ndarray) -> HandRegion:
    """HandLandmarkLandmarksToRoi: the region the next frame's landmarks are read from."""
    sub = points[list(ROI_POINTS), :2]
    wrist = points[0, :2]
    mid = ((points[INDEX_PIP, :2] + points[RING_PIP, :2]) / 2 + points[MIDDLE_PIP, :2]) / 2
    rotation = rotation_of(wrist, mid)
    centre = (sub.min(0) + sub.max(0)) / 2
    c, s = np.cos(-rotation), np.sin(-rotation)
    rel = sub - centre
    turned = np.column_stack([rel[:, 0] * c - rel[:, 1] * s, rel[:, 0] * s + rel[:, 1] * c])
    lo, hi = turned.min(0), turned.max(0)
    pc = (lo + hi) / 2
    c, s = np.cos(rotation), np.sin(rotation)
    cx = pc[0] * c - pc[1] * s + centre[0]
    cy = pc[0] * s + pc[1] * c + centre[1]
    w, h = hi - lo
    return transform_region(cx, cy, w, h, rotation, TRACK_ROI_SCALE, TRACK_ROI_SHIFT_Y)


def choose_hand(hands: list[Hand], width: int, height: int) -> Hand | None:
    """The hand that plays when several are seen: the largest, ties (within a fifth) going to
    the one nearest the frame's centre."""
    if not hands:
        return None
    largest = max(h.region.size for h in hands)
    near = [h for h in hands if h.region.size >= 0.8 * largest]
    centre = np.array([width / 2, height / 2])
    return min(near, key=lambda h: float(np.hypot(*(h.points[:, :2].mean(0) - centre))))


class HandLandmarker:
    """Palm detector + landmark model; :meth:`detect` for photos, :meth:`track` for video."""

    def __init__(self, palm_model: TfliteModel | None = None, landmark_model: TfliteModel | None = None,
                 min_palm_score: float = MIN_PALM_SCORE, min_presence: float = MIN_PRESENCE,
                 max_hands: int = 2) -> None:  # fmt: skip
        self.palm_model = palm_model or load_shipped(PALM_MODEL)
        self.landmark_model = landmark_model or load_shipped(LANDMARK_MODEL)
        self.min_palm_score = min_palm_score
        self.min_presence = min_presence
        self.max_hands = max_hands
        self._tracked: HandRegion | None = None
        self.palm_runs = 0  # how often the palm detector ran (the cost tracking saves)
        # one run of each on a blank frame now: an interpreter's first run prepares its kernels
        # (tens of ms), which would otherwise fall on the first frame a person shows
        self.landmarks(np.zeros((LANDMARK_INPUT, LANDMARK_INPUT, 3), np.uint8), HandRegion(112, 112, 224, 0))
        detect_palms(self.palm_model, np.zeros((LANDMARK_INPUT, LANDMARK_INPUT, 3), np.uint8), 1.0)

    def reset(self) -> None:
        """Forget the tracked hand (the next :meth:`track` detects palms again)."""
        self._tracked = None

    def landmarks(self, rgb: np.ndarray, region: HandRegion) -> Hand:
        """HandLandmarkCpu: the landmarks of the hand in ``region``, with its presence score."""
        out = self.landmark_model(crop_region(rgb, region))
        points = project_landmarks(out["Identity"][0], region)
        return Hand(points, float(out["Identity_1"].reshape(-1)[0]), float(out["Identity_2"].reshape(-1)[0]), region)

    def detect(self, rgb: np.ndarray) -> list[Hand]:
        """Every hand present in one frame (palm detection first): up to ``max_hands``."""
        self.palm_runs += 1
        hands = []
        rgb = as_unit_float(rgb)
        for palm in detect_palms(self.palm_model, rgb, self.min_palm_score, MAX_PALMS_READ):
            region = palm_region(palm)
            if region.size < MIN_REGION:
                continue
            hand = self.landmarks(rgb, region)
            if hand.presence >= self.min_presence:
                hands.append(hand)
                if len(hands) == self.max_hands:
                    break
        return hands

    def find(self, rgb: np.ndarray) -> Hand | None:
        """The hand that plays in a photo (each frame on its own), or None."""
        return choose_hand(self.detect(rgb), rgb.shape[1], rgb.shape[0])

    def track(self, rgb: np.ndarray) -> Hand | None:
        """The hand that plays in a video frame: read where the last frame's landmarks put it,
        and only when it is not there (or there was none), detect palms anew."""
        if self._tracked is not None:
            hand = self.landmarks(rgb, self._tracked)
            if hand.presence >= self.min_presence:
                self._tracked = self._next_region(hand)
                return hand
        hand = self.find(rgb)
        self._tracked = None if hand is None else self._next_region(hand)
        return hand

    @staticmethod
    def _next_region(hand: Hand) -> HandRegion | None:
        region = landmarks_region(hand.points)
        return region if region.size >= MIN_REGION else None
