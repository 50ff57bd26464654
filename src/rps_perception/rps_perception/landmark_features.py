"""What the landmark ELM reads of a hand: 21 points turned into numbers that do not change with
the hand's place, size, in-plane angle or side (left or right, palm or back).

The points are put in the hand's own frame: wrist at the origin, the wrist-to-middle-knuckle
axis pointing up, one palm size as the unit, and mirrored so that the index knuckle is on the
right of the little finger's.  From there: the points' coordinates (x, y and depth z), the
bend at every finger joint, how far each tip is from the wrist and from its own knuckle, and
how far neighbouring tips are apart.
"""

from __future__ import annotations

import numpy as np

WRIST = 0
TIPS = (4, 8, 12, 16, 20)
KNUCKLES = (2, 5, 9, 13, 17)  # the thumb's MCP stands in for its knuckle
CHAINS = ((0, 1, 2, 3, 4), (0, 5, 6, 7, 8), (0, 9, 10, 11, 12), (0, 13, 14, 15, 16), (0, 17, 18, 19, 20))
PALM = (5, 9, 13, 17)  # the palm size is the mean of these knuckles' distances from the wrist ...
PALM_WIDTH = (5, 17)  # ... and of the width between the outer two
Z_WEIGHT = 0.5  # depth is the model's least certain output: it counts half as much as x and y
N_FEATURES = 40 + 20 + 15 + 5 + 5 + 6


def hand_frame(points: np.ndarray) -> np.ndarray:
    """(..., 21, 3) points in the hand's frame: wrist at 0, middle knuckle straight up (+y), palm
    size 1, index knuckle at larger x than the little finger's (so a mirror image gives the same)."""
    p = np.asarray(points, dtype=np.float64)
    p = p - p[..., WRIST : WRIST + 1, :]
    size = (np.linalg.norm(p[..., list(PALM), :], axis=-1).sum(-1)
            + np.linalg.norm(p[..., PALM_WIDTH[0], :] - p[..., PALM_WIDTH[1], :], axis=-1)) / 5  # fmt: skip
    p = p / np.maximum(size, 1e-9)[..., None, None]
    angle = np.arctan2(p[..., 9, 0], -p[..., 9, 1])  # from +y (image y points down) to the middle knuckle
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    x, y = p[..., 0], -p[..., 1]
    turned = np.stack([x * c - y * s, x * s + y * c, p[..., 2]], axis=-1)
    flip = np.where(turned[..., 5, 0] < turned[..., 17, 0], -1.0, 1.0)
    turned[..., 0] *= flip[..., None]
    return turned


def _bends(p: np.ndarray) -> np.ndarray:
    """(n, 15): the cosine of the angle between consecutive bones at each finger's three joints."""
    out = []
    for chain in CHAINS:
        bones = np.diff(p[:, list(chain)], axis=1)
        bones /= np.maximum(np.linalg.norm(bones, axis=-1, keepdims=True), 1e-9)
        out.append(np.sum(bones[:, :-1] * bones[:, 1:], axis=-1))
    return np.concatenate(out, axis=1)


def features_of(many: list[np.ndarray] | np.ndarray) -> np.ndarray:
    """(n, N_FEATURES) float32 features of n hands' (21, 3) landmarks."""
    if len(many) == 0:
        return np.zeros((0, N_FEATURES), np.float32)
    p = hand_frame(np.asarray(many, dtype=np.float64).reshape(-1, 21, 3))
    q = p * (1, 1, Z_WEIGHT)
    tips, knuckles = p[:, list(TIPS)], p[:, list(KNUCKLES)]
    neighbours = np.linalg.norm(tips[:, :-1] - tips[:, 1:], axis=-1)
    thumb = np.linalg.norm(p[:, [4, 4]] - p[:, [5, 17]], axis=-1)
    return np.concatenate([
        q[:, 1:, :2].reshape(len(p), -1), q[:, 1:, 2], _bends(q),
        np.linalg.norm(tips, axis=-1), np.linalg.norm(tips - knuckles, axis=-1), neighbours, thumb,
    ], axis=1).astype(np.float32)  # fmt: skip


def landmark_features(points: np.ndarray) -> np.ndarray:
    """The N_FEATURES float32 features of one hand's (21, 3) landmarks."""
    return features_of(np.asarray(points)[None])[0]
