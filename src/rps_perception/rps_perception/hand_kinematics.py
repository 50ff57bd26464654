"""A kinematic hand: the 21 MediaPipe landmarks of a rock, paper, scissors or other hand pose.

The shipped landmark model is trained on these, never on photographs.  A hand is a wrist, five
knuckles in the palm and three bones per finger; each finger is bent at its three joints and
spread at its knuckle within ranges that make the move; the whole hand is turned in 3D, placed
before a pinhole camera and projected; the points get the landmark model's kind of noise.  All
lengths are in palm lengths (wrist to middle knuckle = 1).  The ranges are choices (the paper
has no such model): each says why next to it.

Landmark order (MediaPipe's): 0 wrist; thumb 1-4 (CMC, MCP, IP, tip); index 5-8, middle 9-12,
ring 13-16, pinky 17-20 (MCP, PIP, DIP, tip).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rps_common.gesture_data import HAND_CLASSES, NONE

MOVES = HAND_CLASSES

FINGERS = ("index", "middle", "ring", "pinky")

# Knuckles in the palm plane (x toward the thumb, y toward the fingers): a right hand's
# proportions from anthropometric tables, wrist at the origin, middle knuckle at (0, 1).
KNUCKLES = {"index": (0.36, 0.95), "middle": (0.05, 1.0), "ring": (-0.22, 0.93), "pinky": (-0.45, 0.80)}
THUMB_BASE = (0.28, 0.22)  # the thumb's CMC joint
# proximal, middle, distal bone lengths (thumb: metacarpal, proximal, distal)
BONES = {"thumb": (0.46, 0.33, 0.27), "index": (0.46, 0.27, 0.22), "middle": (0.51, 0.31, 0.23),
         "ring": (0.47, 0.29, 0.23), "pinky": (0.37, 0.22, 0.20)}  # fmt: skip
FAN = {"index": 5.0, "middle": 0.0, "ring": -5.0, "pinky": -10.0}  # deg: how the fingers fan out at rest
SPREAD = {"index": 15.0, "middle": 4.0, "ring": -10.0, "pinky": -25.0}  # deg: extra at full spread
PERSON_SCALE = 0.08  # relative sd of bone lengths between people
BONE_JITTER = 0.05  # relative sd of each bone on top of that

# Joint flexion (deg) of a finger that is straight, curled into a fist, or half bent
STRAIGHT = ((-15, 20), (0, 20), (0, 15))  # MCP, PIP, DIP: fingers may bend back a little
CURLED = ((55, 100), (75, 115), (25, 80))
HALF = ((15, 70), (20, 80), (5, 60))  # neither: a relaxed or moving finger (the "none" poses)

# Out-of-plane turns the landmark model still reads, and how far the camera may be
YAW = 30.0  # deg, sd of the turn about the hand's long axis (a hand shown to a camera faces it)
MAX_YAW = 65.0  # deg: beyond, the hand is seen edge on
PITCH = 25.0  # deg, sd of the tilt toward or away from the camera
MAX_PITCH = 50.0
DISTANCE = (4.0, 14.0)  # palm lengths from the camera
FOCAL = 6.0  # palm lengths: a hand at 6 is one palm tall on a unit screen (a webcam at arm's length)
NOISE = (0.01, 0.05)  # sd of the landmark noise, palm lengths (the model's jitter on a still hand)
TIP_NOISE = 1.5  # tips (and the thumb) are noisier than knuckles in the model's output
DEPTH_SCALE = 0.4  # the landmark model's depth is flatter than the hand (its normalize_z is 0.4)


@dataclass
class Pose:
    """One sampled hand: its landmarks and what it shows."""

    points: np.ndarray  # (21, 3): x, y image units (y down), z depth in the same units, wrist-relative
    label: str


def _angles(rng: np.random.Generator, ranges) -> np.ndarray:
    return np.radians([rng.uniform(lo, hi) for lo, hi in ranges])


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def finger_states(label: str, rng: np.random.Generator) -> dict[str, tuple]:
    """Flexion ranges of each finger for a move (or a random other pose for "none")."""
    if label == "rock":
        return dict.fromkeys(FINGERS, CURLED)
    if label == "paper":
        return dict.fromkeys(FINGERS, STRAIGHT)
    if label == "scissors":
        return {"index": STRAIGHT, "middle": STRAIGHT, "ring": CURLED, "pinky": CURLED}
    while True:  # any other pattern of straight, half and curled fingers: pointing, horns, three...
        states = {f: (STRAIGHT, HALF, CURLED)[rng.integers(3)] for f in FINGERS}
        if not _is_a_move(states):
            return states


def _is_a_move(states: dict[str, tuple]) -> bool:
    pattern = tuple(states[f] is STRAIGHT for f in FINGERS), tuple(states[f] is CURLED for f in FINGERS)
    return pattern in (((True,) * 4, (False,) * 4), ((False,) * 4, (True,) * 4),
                       ((True, True, False, False), (False, False, True, True)))  # fmt: skip


def thumb_angles(label: str, rng: np.random.Generator) -> tuple[float, tuple[float, float, float]]:
    """The thumb's abduction from the index (deg) and its three flexions (deg) for a move: out for
    paper (sometimes folded, as in "four"), across the fingers or along them in a fist, folded
    onto the curled fingers or free for scissors."""
    out = (rng.uniform(45, 80), (rng.uniform(-5, 20), rng.uniform(0, 20), rng.uniform(0, 20)))
    folded = (rng.uniform(5, 30), (rng.uniform(35, 70), rng.uniform(20, 55), rng.uniform(10, 50)))
    along = (rng.uniform(10, 30), (rng.uniform(5, 30), rng.uniform(0, 30), rng.uniform(0, 30)))
    choice = {"paper": (out, folded, 0.85), "rock": (folded, along, 0.65), "scissors": (folded, out, 0.75)}
    if label in choice:
        a, b, p = choice[label]
        return a if rng.random() < p else b
    return (out, folded, along)[rng.integers(3)]


def hand_points(label: str, rng: np.random.Generator) -> np.ndarray:
    """The (21, 3) landmarks of one hand showing ``label``, in the hand's own frame (x toward the
    thumb, y along the fingers, z out of the palm), palm lengths."""
    scale = 1 + PERSON_SCALE * rng.standard_normal()
    pts = np.zeros((21, 3))
    spread = rng.uniform(0, 1)
    states = finger_states(label, rng)
    for k, finger in enumerate(FINGERS):
        base = 5 + 4 * k
        knuckle = np.array([*KNUCKLES[finger], 0.0]) * scale
        pts[base] = knuckle
        angle = np.radians(FAN[finger] + spread * SPREAD[finger] + rng.normal(0, 2))
        along = np.array([-np.sin(angle), np.cos(angle), 0.0])
        normal = np.array([0.0, 0.0, 1.0])  # fingers curl toward the palm side
        flex = np.cumsum(_angles(rng, states[finger]))
        p = knuckle
        for j, length in enumerate(BONES[finger]):
            length *= scale * (1 + BONE_JITTER * rng.standard_normal())
            p = p + length * (np.cos(flex[j]) * along + np.sin(flex[j]) * normal)
            pts[base + 1 + j] = p
    abduction, thumb_flex = thumb_angles(label, rng)
    a = np.radians(abduction)
    along = np.array([np.sin(a), np.cos(a), 0.2])  # the thumb leaves the palm toward the viewer
    along /= np.linalg.norm(along)
    across = np.array([-1.0, 0.35, 0.9])  # it folds across the palm, toward the little finger
    across -= across @ along * along
    across /= np.linalg.norm(across)
    p = np.array([*THUMB_BASE, 0.05]) * scale
    pts[1] = p
    flex = np.cumsum(np.radians(thumb_flex))
    for j, length in enumerate(BONES["thumb"]):
        length *= scale * (1 + BONE_JITTER * rng.standard_normal())
        p = p + length * (np.cos(flex[j]) * along + np.sin(flex[j]) * across)
        pts[2 + j] = p
    return pts


def seen(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The hand turned, mirrored (left or right), placed before the camera and projected: (21, 3)
    image-plane x, y (y down) and wrist-relative depth z in the same units, with landmark noise."""
    if rng.random() < 0.5:
        points = points * (-1, 1, 1)  # a left hand
    yaw = np.clip(rng.normal(0, YAW), -MAX_YAW, MAX_YAW) + (180 if rng.random() < 0.5 else 0)
    pitch = np.clip(rng.normal(0, PITCH), -MAX_PITCH, MAX_PITCH)
    turn = _rot("z", rng.uniform(-np.pi, np.pi)) @ _rot("x", np.radians(pitch)) @ _rot("y", np.radians(yaw))
    world = points @ turn.T
    depth = rng.uniform(*DISTANCE)
    z = depth + world[:, 2]
    xy = FOCAL * world[:, :2] / z[:, None]
    rel_z = DEPTH_SCALE * FOCAL * world[:, 2] / depth
    out = np.column_stack([xy[:, 0], -xy[:, 1], rel_z - rel_z[0]])
    palm = np.linalg.norm(out[9, :2] - out[0, :2]) + 1e-9
    sd = rng.uniform(*NOISE) * max(palm, FOCAL / depth * 0.5)
    weight = np.ones(21)
    weight[[1, 2, 3, 4, 8, 12, 16, 20]] = TIP_NOISE
    return out + rng.standard_normal((21, 3)) * sd * weight[:, None]


def sample_poses(n_per_class: int, seed: int, classes: tuple[str, ...] = (*MOVES, NONE)) -> list[Pose]:
    """``n_per_class`` seen hands of each class, from one seeded generator."""
    rng = np.random.default_rng(seed)
    return [Pose(seen(hand_points(label, rng), rng), label) for label in classes for _ in range(n_per_class)]
