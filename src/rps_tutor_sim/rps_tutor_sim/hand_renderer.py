"""What the iCub's left eye sees when the tutor shows a move: 320x240 rgb8 scenes.

A hand in rock, paper or scissors (or no hand) is drawn procedurally from its parts (palm,
fingers as two-segment capsules, thumb, forearm, sleeve) in a hand frame whose unit is the palm
width, then placed in a scene with a background, perhaps a face, and the camera's faults.
Everything that varies in real sessions varies here, each draw from the generator passed in:

- skin tones from very light to very dark (palms lighter than backs, as on real hands);
- hand size (15 % of hands are close-ups, as in a photograph), position, rotation, left or
  right hand, palm or back towards the camera, finger spread and curl, forearm in view with or
  without a sleeve;
- lighting level and gradient, white balance, plain / cluttered / textured / skin-coloured
  backgrounds (walls, wood, cardboard), a face (often of the same skin tone) in view;
- camera noise, defocus, motion blur and JPEG artefacts.

The same seed gives the same image, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from rps_common.gesture_data import CLASSES  # noqa: F401  (re-exported: a scene's possible labels)
from rps_common.images import CAMERA_HEIGHT, CAMERA_WIDTH
from rps_common.vocabulary import Move

PALM_PX = (24.0, 62.0)  # palm width in a 320x240 frame: a hand shown at arm's length to 1 m
CLOSE_UP_SHARE = 0.15  # share of hands held close, as in a photograph of one's own hand
CLOSE_UP_PALM_PX = (62.0, 100.0)  # up to the largest palm whose raised fingers still fit in 240 px
#   (1.6 palms above the palm centre, 0.5 below), as in a photo of a hand filling the frame
_SHIFT = 4  # fixed-point bits of cv2 drawing coordinates (1/16 px)
_SCALE = 1 << _SHIFT

# sRGB skin tones from very light to very dark (interpolated; t = 0 .. 1)
SKIN_TONES = np.array(
    [
        (255, 226, 208), (243, 200, 172), (228, 176, 140), (205, 142, 104), (176, 114, 78),
        (140, 88, 58), (105, 66, 44), (78, 50, 36), (56, 37, 29),
    ],
    dtype=np.float64,
)  # fmt: skip
# skin-like but not skin: walls, wood, cardboard, sand (the filter must not take them for a hand)
SKIN_LIKE_OBJECTS = np.array(
    [(233, 196, 160), (210, 170, 120), (190, 140, 95), (160, 110, 70), (222, 184, 135), (245, 215, 180)],
    dtype=np.float64,
)


@dataclass
class Scene:
    """One rendered frame with its ground truth."""

    image: np.ndarray  # (240, 320, 3) uint8 rgb
    label: str  # one of CLASSES
    hand_mask: np.ndarray  # (240, 320) bool, pixels of the hand and forearm (empty for none)
    palm_width: float  # px (0 for none)
    meta: dict = field(default_factory=dict)  # what was drawn: background kind, face, tone, ...


def skin_tone(t: float, rng: np.random.Generator) -> np.ndarray:
    """A skin colour (sRGB 0..255) at darkness ``t`` in [0, 1], with a little hue jitter."""
    pos = float(np.clip(t, 0.0, 1.0)) * (len(SKIN_TONES) - 1)
    i = min(int(pos), len(SKIN_TONES) - 2)
    base = SKIN_TONES[i] * (1 - (pos - i)) + SKIN_TONES[i + 1] * (pos - i)
    jitter = rng.uniform(0.94, 1.06, 3)
    return np.clip(base * jitter, 0, 255)


# ---------------------------------------------------------------------------------- hand model
@dataclass
class _Part:
    kind: str  # "poly", "capsule", "circle"
    points: np.ndarray  # hand-frame coordinates (unit = palm width)
    width: float = 0.0  # capsule thickness / circle radius
    crease: bool = True  # draw its outline as a darker crease where it lies over other parts


def _finger(base: np.ndarray, angle: float, length: float, width: float, curl: float) -> list[_Part]:
    """An extended finger: two capsules from ``base`` pointing along ``angle`` (rad, 0 = up)."""
    d1 = np.array([math.sin(angle), math.cos(angle)])
    mid = base + d1 * length * 0.55
    a2 = angle + curl
    tip = mid + np.array([math.sin(a2), math.cos(a2)]) * length * 0.45
    return [_Part("capsule", np.array([base, mid]), width), _Part("capsule", np.array([mid, tip]), width * 0.92)]


def hand_parts(move: Move, rng: np.random.Generator) -> list[_Part]:
    """The parts of a right hand, palm towards the camera, wrist at (0, 0), fingers up (+y)."""
    parts: list[_Part] = []
    palm_h = rng.uniform(0.9, 1.1)
    knuckle = palm_h
    palm = np.array(
        [(-0.42, 0.0), (0.42, 0.0), (0.5, 0.35 * palm_h), (0.5, knuckle), (0.32, knuckle + 0.05),
         (-0.32, knuckle + 0.05), (-0.5, knuckle), (-0.52, 0.35 * palm_h)]
    )  # fmt: skip
    parts.append(_Part("poly", palm, crease=False))
    widths = rng.uniform(0.19, 0.24) * np.array([1.0, 1.04, 0.98, 0.86])
    lengths = rng.uniform(0.85, 1.1) * np.array([0.95, 1.05, 0.98, 0.76]) * rng.uniform(0.95, 1.05, 4)
    xs = np.array([-0.36, -0.12, 0.12, 0.35])  # index .. pinky (thumb on the -x side)
    if move == Move.PAPER:
        spread = math.radians(rng.uniform(1.0, 13.0))
        angles = np.array([-1.5, -0.5, 0.5, 1.5]) * spread + rng.normal(0, math.radians(2.5), 4)
        extended = [True, True, True, True]
    elif move == Move.SCISSORS:
        spread = math.radians(rng.uniform(6.0, 24.0))
        angles = np.array([-spread, spread * 0.6, 0.0, 0.0]) + rng.normal(0, math.radians(2.5), 4)
        extended = [True, True, False, False]
    else:
        angles = np.zeros(4)
        extended = [False, False, False, False]
    for x, ang, ln, wd, ext in zip(xs, angles, lengths, widths, extended, strict=True):
        base = np.array([x, knuckle - 0.05])
        if ext:
            parts += _finger(base, float(ang), float(ln), float(wd), math.radians(rng.uniform(-4, 14)) * np.sign(x))
        else:  # folded: the proximal phalanx seen end-on, a knuckle bump
            bump = base + np.array([0.0, rng.uniform(0.06, 0.16)])
            parts.append(_Part("capsule", np.array([base - (0, 0.08), bump]), float(wd) * 1.12))
    # thumb
    thumb_base = np.array([-0.46, 0.28 * palm_h])
    if move == Move.PAPER or (move == Move.SCISSORS and rng.random() < 0.15):
        ang = -math.radians(rng.uniform(35.0, 75.0))
        parts += _finger(
            thumb_base, ang, rng.uniform(0.62, 0.78), rng.uniform(0.22, 0.27), math.radians(rng.uniform(-5, 15))
        )
    else:  # folded over the palm / the folded fingers
        tip = np.array([rng.uniform(-0.2, 0.15), knuckle * rng.uniform(0.55, 0.8)])
        parts.append(_Part("capsule", np.array([thumb_base + (0.02, 0.05), tip]), rng.uniform(0.22, 0.26)))
        if rng.random() < 0.5:  # the thumb joint sticking out at the side
            parts.append(_Part("circle", np.array([thumb_base + (-0.02, 0.12)]), rng.uniform(0.1, 0.14)))
    return parts


def forearm_parts(rng: np.random.Generator, length: float = 6.0) -> tuple[list[_Part], float | None]:
    """The forearm from the wrist away from the fingers (-y); returns parts and sleeve start."""
    w0, w1 = rng.uniform(0.72, 0.85), rng.uniform(0.85, 1.05)
    arm = np.array([(-w0 / 2, 0.05), (w0 / 2, 0.05), (w1 / 2, -length), (-w1 / 2, -length)])
    sleeve = -rng.uniform(0.2, 1.8) if rng.random() < 0.55 else None
    return [_Part("poly", arm, crease=False)], sleeve


# ----------------------------------------------------------------------------------- drawing
def _to_px(points: np.ndarray, transform: np.ndarray) -> np.ndarray:
    pts = points @ transform[:, :2].T + transform[:, 2]
    return np.round(pts * _SCALE).astype(np.int32)


def _draw_part(mask: np.ndarray, part: _Part, transform: np.ndarray, scale: float) -> None:
    pts = _to_px(part.points, transform)
    if part.kind == "poly":
        cv2.fillPoly(mask, [pts.reshape(-1, 1, 2)], 255, cv2.LINE_AA, _SHIFT)
    elif part.kind == "capsule":
        thick = max(1, int(round(part.width * scale)))
        (x0, y0), (x1, y1) = pts
        cv2.line(mask, (int(x0), int(y0)), (int(x1), int(y1)), 255, thick, cv2.LINE_AA, _SHIFT)
        r = int(round(part.width * scale * 0.5 * _SCALE))
        for x, y in pts:  # round caps, anti-aliased
            cv2.circle(mask, (int(x), int(y)), r, 255, -1, cv2.LINE_AA, _SHIFT)
    else:
        r = int(round(part.width * scale * _SCALE))
        x, y = pts[0]
        cv2.circle(mask, (int(x), int(y)), r, 255, -1, cv2.LINE_AA, _SHIFT)


def _hand_transform(cx: float, cy: float, scale: float, angle: float, mirror: bool) -> np.ndarray:
    """2x3 affine map: hand frame (unit palm width, +y = fingers) -> image pixels (y down).

    The palm centre (0, 0.55) lands on (cx, cy); ``angle`` turns the hand counter-clockwise;
    ``mirror`` makes a left hand of the right-hand model.
    """
    m = -1.0 if mirror else 1.0
    c, s = math.cos(angle), math.sin(angle)
    return np.array(
        [
            [scale * c * m, -scale * s, cx + scale * s * 0.55],
            [-scale * s * m, -scale * c, cy + scale * c * 0.55],
        ]
    )


def _smooth_noise(shape: tuple[int, int], scale: float, rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    small = rng.random((max(2, int(h / scale)), max(2, int(w / scale)))).astype(np.float32)
    return cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC)


MIN_TONE_CONTRAST = 22.0  # YCrCb distance kept between the hand's tone and any background colour:
#   a wall of exactly the tutor's skin colour hides the hand from any colour filter (and from
#   people); real skin-coloured walls differ from a given person's skin at least this much


CHANCE_SKIN_LIKE_REDRAWN = (
    0.75  # (a probability of redrawing) of uniformly drawn colours that fall in the skin box, this share is
)
#   redrawn: uniform HSV puts about a fifth of all colours there, far more than rooms have;
#   skin-coloured walls, wood and cardboard come from SKIN_LIKE_OBJECTS instead


def _looks_like_skin(rgb: np.ndarray) -> bool:
    y, cr, cb = _ycrcb(rgb)
    return bool(133 <= cr <= 180 and 70 <= cb <= 130 and y >= 20)


def _ycrcb(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(np.clip(rgb, 0, 255).astype(np.uint8).reshape(1, 1, 3), cv2.COLOR_RGB2YCrCb)[0, 0].astype(
        np.float64
    )


def _random_colour(rng: np.random.Generator, skin_like: float = 0.0, avoid: np.ndarray | None = None) -> np.ndarray:
    """A random colour (sRGB), skin-like with probability ``skin_like``, never too near ``avoid``."""
    for _ in range(20):
        if rng.random() < skin_like:
            col = np.clip(SKIN_LIKE_OBJECTS[rng.integers(len(SKIN_LIKE_OBJECTS))] * rng.uniform(0.75, 1.12, 3), 0, 255)
        else:
            hsv = np.uint8([[[rng.integers(0, 180), rng.integers(0, 256), rng.integers(20, 256)]]])
            col = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float64)
            if _looks_like_skin(col) and rng.random() < CHANCE_SKIN_LIKE_REDRAWN:
                continue  # skin-like surfaces come mostly from the explicit skin_like draws
        if avoid is None or np.linalg.norm(_ycrcb(col) - _ycrcb(avoid)) >= MIN_TONE_CONTRAST:
            return col
    return col


def _background(rng: np.random.Generator, h: int, w: int, tone: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """A float32 (h, w, 3) background, 0..255, and its kind."""
    kind = rng.choice(
        ["plain", "gradient", "clutter", "room", "texture", "skin_wall"], p=[0.1, 0.12, 0.3, 0.22, 0.13, 0.13]
    )
    img = np.empty((h, w, 3), np.float32)
    img[:] = _random_colour(rng, 0.1, tone)
    if kind == "gradient":
        c2 = _random_colour(rng, 0.1, tone)
        ramp = np.linspace(0, 1, w if rng.random() < 0.5 else h, dtype=np.float32)
        ramp = ramp[None, :, None] if ramp.size == w else ramp[:, None, None]
        img = img * (1 - ramp) + c2.astype(np.float32) * ramp
    if kind in ("clutter", "room"):
        n = rng.integers(4, 25) if kind == "clutter" else rng.integers(2, 7)
        for _ in range(n):
            col = tuple(float(v) for v in _random_colour(rng, 0.2 if kind == "room" else 0.12, tone))
            shape = rng.integers(3) if kind == "clutter" else 0
            x0, y0 = int(rng.integers(-40, w)), int(rng.integers(-40, h))
            if shape == 0:
                sz = (
                    (int(rng.integers(20, w)), int(rng.integers(20, h)))
                    if kind == "room"
                    else (int(rng.integers(8, 120)), int(rng.integers(8, 120)))
                )
                cv2.rectangle(img, (x0, y0), (x0 + sz[0], y0 + sz[1]), col, -1)
            elif shape == 1:
                cv2.circle(img, (x0, y0), int(rng.integers(5, 60)), col, -1, cv2.LINE_AA)
            else:
                cv2.line(
                    img,
                    (x0, y0),
                    (int(rng.integers(0, w)), int(rng.integers(0, h))),
                    col,
                    int(rng.integers(1, 12)),
                    cv2.LINE_AA,
                )
    if kind == "texture":
        c2 = _random_colour(rng, 0.15, tone).astype(np.float32)
        t = _smooth_noise((h, w), rng.uniform(2, 40), rng)[:, :, None]
        img = img * (1 - t) + c2 * t
    if kind == "skin_wall":  # a large skin-coloured surface: wall, door, table, cardboard
        col = _random_colour(rng, 1.0, tone).astype(np.float32)
        region = np.zeros((h, w), np.uint8)
        x0, x1 = sorted(rng.integers(-w // 2, w + w // 2, 2))
        y0, y1 = sorted(rng.integers(-h // 2, h + h // 2, 2))
        if x1 - x0 < w // 3:
            x0, x1 = 0, w
        cv2.rectangle(region, (int(x0), int(y0)), (int(x1), int(y1)), 1, -1)
        grain = (
            1.0 + 0.12 * (_smooth_noise((h, w), rng.uniform(1, 8), rng)[:, :, None] - 0.5)
            if rng.random() < 0.5
            else 1.0
        )
        img = np.where(region[:, :, None] > 0, col * grain, img)
    if rng.random() < 0.5:  # fine texture everywhere
        img = img * (1.0 + rng.uniform(0.02, 0.15) * (_smooth_noise((h, w), rng.uniform(1, 4), rng)[:, :, None] - 0.5))
    return img.astype(np.float32), str(kind)


def _draw_face(
    img: np.ndarray, rng: np.random.Generator, tone: np.ndarray, avoid: tuple[float, float, float] | None
) -> np.ndarray:
    """Draw a face (head, hair, eyes, brows, mouth, neck and shirt); returns its skin mask."""
    h, w = img.shape[:2]
    fh = rng.uniform(60, 150)
    fw = fh * rng.uniform(0.68, 0.8)
    for _ in range(10):
        cx, cy = rng.uniform(-0.1 * w, 1.1 * w), rng.uniform(-0.1 * h, 0.8 * h)
        if avoid is None or math.hypot(cx - avoid[0], cy - avoid[1]) > avoid[2] + fw * 0.6:
            break
    skin = np.zeros((h, w), np.uint8)
    centre = (int(cx * _SCALE), int(cy * _SCALE))
    cv2.ellipse(
        skin,
        (int(cx * _SCALE), int((cy + fh * 0.75) * _SCALE)),
        (int(fw * 0.22 * _SCALE), int(fh * 0.4 * _SCALE)),
        0,
        0,
        360,
        255,
        -1,
        cv2.LINE_AA,
        _SHIFT,
    )  # neck
    shirt = tuple(float(v) for v in _random_colour(rng))
    cv2.ellipse(
        img, (int(cx), int(cy + fh * 1.25)), (int(fw * 1.3), int(fh * 0.5)), 0, 180, 360, shirt, -1, cv2.LINE_AA
    )
    tilt = rng.uniform(-15, 15)
    cv2.ellipse(skin, centre, (int(fw / 2 * _SCALE), int(fh / 2 * _SCALE)), tilt, 0, 360, 255, -1, cv2.LINE_AA, _SHIFT)
    shade = 0.85 + 0.2 * rng.random()
    alpha = skin.astype(np.float32)[:, :, None] / 255.0
    img[:] = img * (1 - alpha) + (tone * shade).astype(np.float32) * alpha
    hair = tuple(float(v) for v in np.array(_random_colour(rng)) * rng.uniform(0.1, 0.7))
    if rng.random() < 0.85:
        cv2.ellipse(
            img, (int(cx), int(cy - fh * 0.18)), (int(fw * 0.56), int(fh * 0.42)), tilt, 180, 360, hair, -1, cv2.LINE_AA
        )
    eye_y = cy - fh * 0.05
    dark = tuple(float(v) for v in tone * 0.25)
    for side in (-1, 1):
        ex = cx + side * fw * 0.2
        cv2.ellipse(
            img,
            (int(ex), int(eye_y)),
            (max(2, int(fw * 0.1)), max(1, int(fh * 0.04))),
            0,
            0,
            360,
            (235, 235, 230),
            -1,
            cv2.LINE_AA,
        )
        cv2.circle(img, (int(ex), int(eye_y)), max(1, int(fh * 0.03)), (40, 30, 25), -1, cv2.LINE_AA)
        cv2.line(
            img,
            (int(ex - fw * 0.1), int(eye_y - fh * 0.09)),
            (int(ex + fw * 0.1), int(eye_y - fh * 0.1)),
            hair,
            max(1, int(fh * 0.025)),
            cv2.LINE_AA,
        )
    cv2.ellipse(
        img,
        (int(cx), int(cy + fh * 0.25)),
        (int(fw * 0.18), max(1, int(fh * 0.035))),
        0,
        0,
        360,
        (150, 60, 60),
        -1,
        cv2.LINE_AA,
    )
    cv2.line(img, (int(cx), int(eye_y + fh * 0.05)), (int(cx), int(cy + fh * 0.13)), dark, 1, cv2.LINE_AA)
    return skin > 127


def _draw_hand(img: np.ndarray, move: Move, rng: np.random.Generator, tone: np.ndarray, palm_px: float,
               centre: tuple[float, float], angle: float, mirror: bool, palm_side: bool) -> np.ndarray:  # fmt: skip
    """Composite one hand (with forearm) into ``img``; returns its coverage mask (uint8)."""
    h, w = img.shape[:2]
    transform = _hand_transform(centre[0], centre[1], palm_px, angle, mirror)
    parts = hand_parts(move, rng)
    arm, sleeve_at = forearm_parts(rng)
    coverage = np.zeros((h, w), np.uint8)
    crease = np.zeros((h, w), np.uint8)
    for part in arm + parts:
        layer = np.zeros((h, w), np.uint8)
        _draw_part(layer, part, transform, palm_px)
        if part.crease:  # outline of this part over what is already drawn
            edge = cv2.morphologyEx(layer, cv2.MORPH_GRADIENT, np.ones((2, 2), np.uint8))
            crease = np.maximum(crease, cv2.min(edge, coverage))
        coverage = np.maximum(coverage, layer)
    alpha = coverage.astype(np.float32) / 255.0
    # shading: darker towards the silhouette, a light gradient across the hand, creases
    dist = cv2.distanceTransform((coverage > 127).astype(np.uint8), cv2.DIST_L2, 3)
    rim = np.clip(dist / max(1.5, 0.12 * palm_px), 0, 1)
    light_dir = rng.uniform(0, 2 * math.pi)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    grad = ((xx - centre[0]) * math.cos(light_dir) + (yy - centre[1]) * math.sin(light_dir)) / (2.5 * palm_px)
    shade = (0.72 + 0.28 * rim) * (1.0 + rng.uniform(0.05, 0.25) * np.clip(grad, -1, 1))
    shade *= 1.0 - rng.uniform(0.15, 0.45) * (crease.astype(np.float32) / 255.0)
    colour = np.empty((h, w, 3), np.float32)
    colour[:] = tone
    if palm_side:  # palms are lighter and pinker than backs, the more so the darker the skin
        palm_tone = tone + (np.array([235.0, 190.0, 170.0]) - tone) * rng.uniform(0.15, 0.45)
        hand_only = np.zeros((h, w), np.uint8)
        for part in parts:
            _draw_part(hand_only, part, transform, palm_px)
        mix = cv2.GaussianBlur(hand_only, (0, 0), max(1.0, palm_px * 0.08)).astype(np.float32)[:, :, None] / 255.0
        colour = colour * (1 - mix) + palm_tone.astype(np.float32) * mix
    colour *= shade[:, :, None]
    if not palm_side:  # nails on the back of the fingers
        for part in parts:
            if part.kind == "capsule" and part.width < 0.3:
                tip = _to_px(part.points[-1:], transform)[0] / _SCALE
                r = max(1, int(part.width * palm_px * 0.3))
                cv2.circle(
                    colour,
                    (int(tip[0]), int(tip[1])),
                    r,
                    tuple(float(v) for v in np.minimum(tone * 1.15 + 20, 255)),
                    -1,
                    cv2.LINE_AA,
                )
    if sleeve_at is not None:
        sleeve = np.zeros((h, w), np.uint8)
        y0 = sleeve_at
        band = np.array([(-1.0, y0), (1.0, y0), (1.2, -8.0), (-1.2, -8.0)])
        cv2.fillPoly(sleeve, [_to_px(band, transform).reshape(-1, 1, 2)], 255, cv2.LINE_AA, _SHIFT)
        s_alpha = sleeve.astype(np.float32)[:, :, None] / 255.0
        colour = colour * (1 - s_alpha) + _random_colour(rng).astype(np.float32) * s_alpha
        alpha = np.maximum(alpha, sleeve.astype(np.float32) / 255.0 * (coverage > 0))
        coverage = np.where(sleeve > 127, 0, coverage).astype(np.uint8)
    # a soft shadow on the background
    if rng.random() < 0.6:
        off = rng.uniform(-0.15, 0.15, 2) * palm_px
        m = np.float32([[1, 0, off[0]], [0, 1, off[1]]])
        shadow = cv2.GaussianBlur(
            cv2.warpAffine((alpha * 255).astype(np.uint8), m, (w, h)), (0, 0), max(1.0, palm_px * 0.1)
        )
        img *= 1.0 - rng.uniform(0.1, 0.35) * (shadow.astype(np.float32)[:, :, None] / 255.0)
    a = alpha[:, :, None]
    img[:] = img * (1 - a) + colour * a
    return coverage


def _camera(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Lighting, white balance, blur, noise and compression of a float (h, w, 3) image."""
    h, w = img.shape[:2]
    img = img * rng.uniform(0.65, 1.3)
    if rng.random() < 0.6:
        ang = rng.uniform(0, 2 * math.pi)
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        ramp = ((xx - w / 2) * math.cos(ang) + (yy - h / 2) * math.sin(ang)) / max(w, h)
        img = img * (1.0 + rng.uniform(0.1, 0.6) * ramp)[:, :, None]
    wb = np.array([rng.uniform(0.86, 1.14), rng.uniform(0.96, 1.04), rng.uniform(0.86, 1.14)], np.float32)
    img = img * wb
    sigma = rng.uniform(0.0, 1.2)
    if sigma > 0.3:
        img = cv2.GaussianBlur(img, (0, 0), sigma)
    if rng.random() < 0.3:  # motion blur along a random direction
        n = int(rng.integers(3, 10))
        k = np.zeros((n, n), np.float32)
        k[n // 2, :] = 1.0 / n
        rot = cv2.getRotationMatrix2D(((n - 1) / 2, (n - 1) / 2), rng.uniform(0, 180), 1.0)
        k = cv2.warpAffine(k, rot, (n, n))
        img = cv2.filter2D(img, -1, k / max(k.sum(), 1e-6))
    img = img + rng.normal(0.0, rng.uniform(1.0, 7.0), img.shape).astype(np.float32)
    out = np.clip(img, 0, 255).astype(np.uint8)
    if rng.random() < 0.3:
        ok, enc = cv2.imencode(".jpg", out[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(40, 92))])
        if ok:
            out = cv2.imdecode(enc, cv2.IMREAD_COLOR)[:, :, ::-1].copy()
    return out


def render_scene(label: str | Move | None, rng: np.random.Generator, width: int = CAMERA_WIDTH,
                 height: int = CAMERA_HEIGHT) -> Scene:  # fmt: skip
    """Render one frame showing ``label`` (a Move, its word, or None / "none" for no hand)."""
    if isinstance(label, str):
        label = None if label == "none" else Move.from_word(label)
    darkness = float(rng.beta(1.1, 1.1))
    tone = skin_tone(darkness, rng)
    img, kind = _background(rng, height, width, tone if label is not None else None)
    meta: dict = {"background": kind, "darkness": round(darkness, 3), "face": False}
    hand_mask = np.zeros((height, width), bool)
    palm_px = 0.0
    centre = None
    if label is not None:
        scale = min(width / CAMERA_WIDTH, height / CAMERA_HEIGHT)
        if rng.random() < CLOSE_UP_SHARE:  # a hand held close to the eye: large, fingers still in view
            palm_px = float(rng.uniform(*CLOSE_UP_PALM_PX)) * scale
            low = min(1.6 * palm_px, height - 0.5 * palm_px)  # raised fingertips reach about 1.6 palms up
            cx = float(rng.uniform(1.2 * palm_px, width - 1.2 * palm_px))
            centre = (cx, float(rng.uniform(low, height - 0.5 * palm_px)))
        else:
            palm_px = float(rng.uniform(*PALM_PX)) * scale
            reach = 1.2 * palm_px
            centre = (float(rng.uniform(reach, width - reach)), float(rng.uniform(reach * 0.8, height - reach * 0.5)))
        meta["centre"] = (round(centre[0], 1), round(centre[1], 1))
    if rng.random() < 0.45:  # a face in view, usually of the tutor (same tone)
        face_tone = tone if rng.random() < 0.8 else skin_tone(rng.random(), rng)
        avoid = (centre[0], centre[1] - palm_px, 2.2 * palm_px) if centre is not None else None
        _draw_face(img, rng, face_tone, avoid)
        meta["face"] = True
    if label is not None:
        # fingers mostly up, the forearm towards the bottom or a side of the frame
        angle = math.radians(rng.normal(0.0, 35.0)) if rng.random() < 0.85 else math.radians(rng.uniform(-110, 110))
        cov = _draw_hand(
            img, label, rng, tone, palm_px, centre, angle, bool(rng.random() < 0.5), bool(rng.random() < 0.55)
        )
        hand_mask = cov > 127
    elif rng.random() < 0.25:  # a bare forearm crossing the view, no hand
        arm_tone = tone * rng.uniform(0.9, 1.05)
        p0 = (int(rng.integers(0, width)), int(height + 10))
        p1 = (int(rng.integers(0, width)), int(rng.integers(height // 3, height)))
        thick = int(rng.uniform(18, 45))
        layer = np.zeros((height, width), np.uint8)
        cv2.line(layer, p0, p1, 255, thick, cv2.LINE_AA)
        a = layer.astype(np.float32)[:, :, None] / 255.0
        img[:] = img * (1 - a) + arm_tone.astype(np.float32) * a
    image = _camera(img, rng)
    name = "none" if label is None else label.word
    meta["palm_px"] = round(palm_px, 1)
    return Scene(image=image, label=name, hand_mask=hand_mask, palm_width=palm_px, meta=meta)


ROBOT_TONE_DARKNESS = 0.15  # the iCub's pale hand covers


def hand_picture(move: Move | str, size: int = 200, seed: int = 0) -> np.ndarray:
    """A (size, size, 3) uint8 rgb picture of one hand showing ``move``, fingers up, on a plain
    light background: the robot's move as the play page draws it."""
    move = Move.from_word(move) if isinstance(move, str) else move
    rng = np.random.default_rng(seed)
    img = np.full((size, size, 3), 235.0, np.float32)
    palm_px = size * 0.26
    _draw_hand(img, move, rng, skin_tone(ROBOT_TONE_DARKNESS, rng), palm_px, (size / 2, size * 0.62), 0.0,
               False, False)  # fmt: skip
    return np.clip(img, 0, 255).astype(np.uint8)


def scene_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of image ``index`` of a data set rendered with ``seed`` (independent streams)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([int(seed), int(index), 0x68616E64])))
