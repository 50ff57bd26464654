"""Palm detection, as MediaPipe's ``palm_detection_cpu.pbtxt`` graph does it, in numpy.

Each function names the calculator of that graph (or of
``hand_landmark/palm_detection_detection_to_roi.pbtxt``) it stands for; the constants are that
graph's options.  Coordinates are pixels of the frame throughout (MediaPipe keeps them
normalised; pixels make the rotated regions exact on frames that are not square).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

PALM_INPUT = 192  # ImageToTensorCalculator: output_tensor_width / height
# SsdAnchorsCalculator options
ANCHOR_STRIDES = (8, 16, 16, 16)
ANCHORS_PER_LAYER = 2  # aspect_ratios [1.0] plus the interpolated scale (interpolated_scale_aspect_ratio 1.0)
ANCHOR_OFFSET = 0.5
# TensorsToDetectionsCalculator options
NUM_KEYPOINTS = 7  # wrist, index/middle/ring/pinky knuckles, two of the thumb
SCORE_CLIP = 100.0  # score_clipping_thresh
MIN_PALM_SCORE = 0.5  # min_score_thresh (and the legacy solution's min_detection_confidence)
# NonMaxSuppressionCalculator options
NMS_IOU = 0.3  # min_suppression_threshold, IoU, algorithm WEIGHTED
# PalmDetectionDetectionToRoi: DetectionsToRectsCalculator and RectTransformationCalculator options
WRIST, MIDDLE_KNUCKLE = 0, 2  # rotation_vector_start / end_keypoint_index
PALM_ROI_SCALE = 2.6  # scale_x, scale_y
PALM_ROI_SHIFT_Y = -0.5  # shift_y


@dataclass
class Letterbox:
    """ImageToTensorCalculator with keep_aspect_ratio: the frame scaled by ``scale`` and centred,
    offset by (``dx``, ``dy``) tensor pixels, zero border (BORDER_ZERO)."""

    scale: float
    dx: float
    dy: float

    def to_frame(self, xy: np.ndarray) -> np.ndarray:
        """Tensor pixel coordinates (..., 2) to frame pixels (DetectionLetterboxRemovalCalculator)."""
        return (xy - (self.dx, self.dy)) / self.scale


@dataclass
class Palm:
    """One palm detection in frame pixels."""

    score: float
    box: np.ndarray  # (4,) x_center, y_center, width, height
    keypoints: np.ndarray  # (7, 2)


@dataclass
class HandRegion:
    """A rotated square region of the frame that holds a hand: what the landmark model reads."""

    cx: float
    cy: float
    size: float  # side, pixels
    rotation: float  # radians: the angle that turns the wrist-to-fingers direction upright


def as_unit_float(rgb: np.ndarray) -> np.ndarray:
    """A uint8 frame as float32 in [0, 1] (a float32 frame as it is): the models' value range.
    Converting the frame once is cheaper than converting each model's input."""
    return rgb if rgb.dtype == np.float32 else rgb.astype(np.float32) * np.float32(1 / 255)


def letterbox(rgb: np.ndarray, size: int = PALM_INPUT) -> tuple[np.ndarray, Letterbox]:
    """ImageToTensorCalculator: the (1, size, size, 3) float32 tensor in [0, 1] and its letterbox
    (``rgb``: uint8, or float32 in [0, 1])."""
    h, w = rgb.shape[:2]
    scale = size / max(h, w)
    dx, dy = (size - w * scale) / 2, (size - h * scale) / 2
    matrix = np.float32([[scale, 0, dx], [0, scale, dy]])
    tensor = cv2.warpAffine(as_unit_float(rgb), matrix, (size, size), flags=cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_CONSTANT, borderValue=0)  # fmt: skip
    return tensor[None], Letterbox(scale, dx, dy)


def ssd_anchors(size: int = PALM_INPUT) -> np.ndarray:
    """SsdAnchorsCalculator with fixed_anchor_size: the (2016, 2) anchor centres, normalised.

    Consecutive layers of the same stride share one feature map; each of its cells gets
    ANCHORS_PER_LAYER anchors per layer (all of size 1, so only the centres matter)."""
    centres = []
    layer = 0
    while layer < len(ANCHOR_STRIDES):
        stride = ANCHOR_STRIDES[layer]
        same = 0
        while layer < len(ANCHOR_STRIDES) and ANCHOR_STRIDES[layer] == stride:
            same += 1
            layer += 1
        cells = int(np.ceil(size / stride))
        ys, xs = np.mgrid[0:cells, 0:cells]
        grid = np.stack([(xs + ANCHOR_OFFSET) / cells, (ys + ANCHOR_OFFSET) / cells], -1).reshape(-1, 1, 2)
        centres.append(np.repeat(grid, same * ANCHORS_PER_LAYER, axis=1).reshape(-1, 2))
    return np.concatenate(centres).astype(np.float32)


ANCHORS = ssd_anchors()


def decode_palms(raw_boxes: np.ndarray, raw_scores: np.ndarray, min_score: float = MIN_PALM_SCORE,
                 size: int = PALM_INPUT) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """TensorsToDetectionsCalculator: the detections above ``min_score``, in tensor pixels.

    ``raw_boxes`` (2016, 18): per anchor x, y, w, h then 7 keypoints (x, y), relative to the
    anchor centre in tensor pixels (reverse_output_order); ``raw_scores`` (2016,) are logits,
    clipped to +-SCORE_CLIP and passed through a sigmoid.  Returns scores (n,), boxes (n, 4) as
    x_center, y_center, w, h and keypoints (n, 7, 2)."""
    scores = 1 / (1 + np.exp(-np.clip(raw_scores.reshape(-1), -SCORE_CLIP, SCORE_CLIP)))
    keep = np.flatnonzero(scores >= min_score)
    raw = raw_boxes.reshape(-1, 4 + 2 * NUM_KEYPOINTS)[keep]
    centre = ANCHORS[keep] * size
    boxes = raw[:, :4].copy()
    boxes[:, :2] += centre
    keypoints = raw[:, 4:].reshape(-1, NUM_KEYPOINTS, 2) + centre[:, None, :]
    return scores[keep], boxes, keypoints


def _iou(box: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Intersection over union of one (4,) centre-size box with (n, 4) others."""
    lo = np.maximum(box[:2] - box[2:] / 2, boxes[:, :2] - boxes[:, 2:] / 2)
    hi = np.minimum(box[:2] + box[2:] / 2, boxes[:, :2] + boxes[:, 2:] / 2)
    inter = np.prod(np.clip(hi - lo, 0, None), axis=1)
    union = np.prod(box[2:]) + np.prod(boxes[:, 2:], axis=1) - inter
    return np.where(union > 0, inter / np.maximum(union, 1e-12), 0.0)


def weighted_nms(scores: np.ndarray, boxes: np.ndarray, keypoints: np.ndarray,
                 iou: float = NMS_IOU) -> list[tuple[float, np.ndarray, np.ndarray]]:  # fmt: skip
    """NonMaxSuppressionCalculator, WEIGHTED: the best remaining detection and every other that
    overlaps it by more than ``iou`` are merged into their score-weighted mean box and keypoints,
    with the best one's score; best first."""
    order = np.argsort(-scores, kind="stable")
    out = []
    while len(order):
        best = order[0]
        overlap = _iou(boxes[best], boxes[order]) > iou
        group = order[overlap]
        w = scores[group][:, None]
        box = (boxes[group] * w).sum(0) / w.sum()
        kps = (keypoints[group] * w[:, :, None]).sum(0) / w.sum()
        out.append((float(scores[best]), box, kps))
        order = order[~overlap]
    return out


def detect_palms(model, rgb: np.ndarray, min_score: float = MIN_PALM_SCORE, max_palms: int = 2) -> list[Palm]:
    """PalmDetectionCpu on one frame: up to ``max_palms`` palms, best first, in frame pixels
    (ClipDetectionVectorSizeCalculator keeps the legacy solution's max_num_hands = 2)."""
    tensor, box = letterbox(rgb)
    out = model(tensor)
    scores, boxes, keypoints = decode_palms(out["Identity"][0], out["Identity_1"][0], min_score)
    palms = []
    for score, b, kps in weighted_nms(scores, boxes, keypoints)[:max_palms]:
        centre = box.to_frame(b[:2])
        palms.append(Palm(score, np.concatenate([centre, b[2:] / box.scale]), box.to_frame(kps)))
    return palms


def normalize_radians(angle: float) -> float:
    """An angle in [-pi, pi) (MediaPipe's NormalizeRadians)."""
    return angle - 2 * np.pi * np.floor((angle + np.pi) / (2 * np.pi))


def rotation_of(start: np.ndarray, end: np.ndarray) -> float:
    """DetectionsToRectsCalculator's rotation: the angle that turns the vector from ``start`` to
    ``end`` (frame pixels, y down) to point up (rotation_vector_target_angle_degrees 90)."""
    return normalize_radians(np.pi / 2 - np.arctan2(-(end[1] - start[1]), end[0] - start[0]))


def transform_region(cx: float, cy: float, w: float, h: float, rotation: float, scale: float,
                     shift_y: float) -> HandRegion:  # fmt: skip
    """RectTransformationCalculator with square_long: shift along the rotated y axis by
    ``shift_y`` of the height, make square on the long side, scale."""
    cx -= h * shift_y * np.sin(rotation)
    cy += h * shift_y * np.cos(rotation)
    return HandRegion(float(cx), float(cy), float(max(w, h) * scale), float(rotation))


def palm_region(palm: Palm) -> HandRegion:
    """PalmDetectionDetectionToRoi: the region of the hand around a detected palm."""
    rotation = rotation_of(palm.keypoints[WRIST], palm.keypoints[MIDDLE_KNUCKLE])
    cx, cy, w, h = palm.box
    return transform_region(cx, cy, w, h, rotation, PALM_ROI_SCALE, PALM_ROI_SHIFT_Y)
