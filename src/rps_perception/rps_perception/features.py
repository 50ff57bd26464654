"""Shape features of a hand candidate, in units of its palm radius R.

Rock, paper and scissors differ in how many fingers leave the palm, so the features count
what crosses circles around the palm centre (a finger is a run of skin on a ring), describe the
outline's extent in every direction (rotation-invariant Fourier magnitudes and quantiles), and
add classic region measures (solidity, convexity defects, Hu moments, holes) and a small
orientation-normalised silhouette.  All of them are invariant to the hand's size and position;
all but the silhouette to its rotation and to left versus right.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from rps_perception.hand_finder import CROP_RADII, Candidate

RING_RADII = np.linspace(1.2, 3.6, 13)  # in R: from just outside the palm to past the fingertips
RING_SAMPLES = 120  # points per ring (a finger of width 0.4 R at 3 R covers about 2.5 of them)
RAY_ANGLES = 64  # rays of the angular extent profile
RAY_STEPS = np.linspace(0.5, CROP_RADII, 36)  # sample radii along a ray, in R
FOURIER_TERMS = 12
SILHOUETTE_SIZE = 16  # the normalised silhouette is 16 x 16 over [-4 R, 4 R]^2

_ring_theta = np.linspace(0.0, 2 * math.pi, RING_SAMPLES, endpoint=False)
_RING_DX = np.cos(_ring_theta)[None, :] * RING_RADII[:, None]
_RING_DY = np.sin(_ring_theta)[None, :] * RING_RADII[:, None]
_ray_theta = np.linspace(0.0, 2 * math.pi, RAY_ANGLES, endpoint=False)
_RAY_DX = np.cos(_ray_theta)[:, None] * RAY_STEPS[None, :]
_RAY_DY = np.sin(_ray_theta)[:, None] * RAY_STEPS[None, :]
_ALL_DX = np.concatenate([_RING_DX.ravel(), _RAY_DX.ravel()])
_ALL_DY = np.concatenate([_RING_DY.ravel(), _RAY_DY.ravel()])
_QUANTILE_INDEX = np.minimum((np.array([0.10, 0.25, 0.50, 0.75, 0.90, 1.0]) * RAY_ANGLES).astype(int), RAY_ANGLES - 1)


PATCH_SIZE = 32  # grey-level patch over [-4 R, 4 R]^2, same orientation as the silhouette
# gradient histograms of the patch: the edges of fingers show even where the skin mask has
# merged the hand with a skin-coloured background
_HOG = cv2.HOGDescriptor((PATCH_SIZE, PATCH_SIZE), (16, 16), (8, 8), (8, 8), 9)


def _feature_names() -> list[str]:
    names = [f"ring_runs_{r:.1f}" for r in RING_RADII] + [f"ring_cover_{r:.1f}" for r in RING_RADII]
    names += ["extent_mean"] + [f"extent_fourier_{k}" for k in range(1, FOURIER_TERMS + 1)]
    names += [f"extent_q{q}" for q in (10, 25, 50, 75, 90, 100)]  # order statistics of the profile
    names += ["fingers_2r", "fingers_2_6r", "widest_gap"]
    names += ["area_r2", "solidity", "compactness", "defects_05", "defects_10", "defect_depth_max",
              "hole_fraction", "holes", "touches_border", "elongation", "beyond_crop", "radius_frac"]  # fmt: skip
    names += [f"hu_{i}" for i in range(7)]
    names += [f"sil_{i}" for i in range(SILHOUETTE_SIZE * SILHOUETTE_SIZE)]
    names += [f"hog_{i}" for i in range(_HOG.getDescriptorSize())]
    return names


FEATURE_NAMES = tuple(_feature_names())
N_FEATURES = len(FEATURE_NAMES)


def _sample(mask: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    h, w = mask.shape
    xi = np.rint(xs).astype(np.int64)
    yi = np.rint(ys).astype(np.int64)
    inside = (xi >= 0) & (xi < w) & (yi >= 0) & (yi < h)
    out = np.zeros(xs.shape, np.uint8)
    out[inside] = mask[yi[inside], xi[inside]]
    return out


def candidate_features(cand: Candidate, grey: np.ndarray) -> np.ndarray:
    """The feature vector (float32, len N_FEATURES) of one candidate of the (H, W) uint8 frame ``grey``."""
    image_shape = grey.shape
    mask, (cx, cy), r = cand.mask, cand.centre, cand.radius
    f: list[float] = []
    # rings: runs of skin (fingers, forearm) and coverage at each radius
    both = _sample(mask, cx + _ALL_DX * r, cy + _ALL_DY * r)  # rings and rays in one lookup
    rings = both[: _RING_DX.size].reshape(_RING_DX.shape)
    rays = both[_RING_DX.size :].reshape(_RAY_DX.shape)
    starts = (rings[:, :] == 1) & (np.concatenate([rings[:, -1:], rings[:, :-1]], axis=1) == 0)
    runs = starts.sum(axis=1).astype(np.float64)
    full = rings.all(axis=1)
    runs[full] = 0.0  # a closed ring (a face, a wall) has no separate runs
    f += runs.tolist() + rings.mean(axis=1).tolist()
    # angular extent profile: how far skin reaches, contiguously from the palm, along each ray
    broken = np.cumprod(rays, axis=1)
    extent = RAY_STEPS[np.maximum(broken.sum(axis=1) - 1, 0)] * (broken[:, 0] > 0)
    spec = np.abs(np.fft.rfft(extent))
    f.append(spec[0] / RAY_ANGLES)
    f += (spec[1 : FOURIER_TERMS + 1] / max(spec[0], 1e-6)).tolist()
    f += np.sort(extent)[_QUANTILE_INDEX].tolist()
    f.append(float(runs[np.argmin(np.abs(RING_RADII - 2.0))]))
    f.append(float(runs[np.argmin(np.abs(RING_RADII - 2.6))]))
    outside = extent < 1.5
    f.append(_longest_circular_run(outside) / RAY_ANGLES)
    # region measures inside the crop disc
    disc = np.zeros_like(mask)
    cv2.circle(disc, (int(round(cx)), int(round(cy))), int(round(CROP_RADII * r)), 1, -1)
    clipped = mask & disc
    area = float(clipped.sum())
    contours, _ = cv2.findContours(clipped, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    contour = max(contours, key=cv2.contourArea) if contours else None
    hull_area, perimeter, d05, d10, dmax = 1.0, 1.0, 0.0, 0.0, 0.0
    if contour is not None and len(contour) >= 5:
        hull_idx = cv2.convexHull(contour, returnPoints=False)
        hull_area = max(cv2.contourArea(contour[hull_idx[:, 0]]), 1.0)
        perimeter = cv2.arcLength(contour, True)
        try:
            defects = cv2.convexityDefects(contour, hull_idx)
        except cv2.error:  # self-intersecting hull order on odd contours
            defects = None
        if defects is not None:
            depth = defects[:, 0, 3] / 256.0 / r
            d05, d10, dmax = float((depth > 0.5).sum()), float((depth > 1.0).sum()), float(depth.max())
    holes = cand.holes
    n_holes = cv2.connectedComponents(holes, connectivity=8)[0] - 1 if holes.any() else 0
    m = cv2.moments(clipped, binaryImage=True)
    elong = 1.0
    if m["m00"] > 0:
        mu20, mu02, mu11 = m["mu20"] / m["m00"], m["mu02"] / m["m00"], m["mu11"] / m["m00"]
        common = math.sqrt(max((mu20 - mu02) ** 2 + 4 * mu11**2, 0.0))
        lam1, lam2 = (mu20 + mu02 + common) / 2, (mu20 + mu02 - common) / 2
        elong = math.sqrt(max(lam2, 1e-9) / max(lam1, 1e-9))
    f += [
        area / (math.pi * r * r), area / hull_area, perimeter**2 / (4 * math.pi * max(area, 1.0)), d05, d10, dmax,
        float(holes.sum()) / max(float(mask.sum()), 1.0), float(min(n_holes, 5)), float(cand.touches_border), elong,
        float(cand.area) * cand.scale**2 / max(area, 1.0), r / cand.scale / max(image_shape),
    ]  # fmt: skip
    hu = cv2.HuMoments(m).ravel()
    f += (-np.sign(hu) * np.log10(np.abs(hu) + 1e-30) / 10.0).tolist()
    sil, rot = _silhouette(clipped, cx, cy, r, m)
    return np.concatenate([np.asarray(f, dtype=np.float32), sil.ravel(), _patch_hog(grey, cand, rot)])


def _patch_hog(grey: np.ndarray, cand: Candidate, crop_to_sil: np.ndarray) -> np.ndarray:
    """HOG of the grey frame around the candidate, mapped like the silhouette (32 x 32)."""
    s = cand.scale
    # image px -> crop px: (p - origin) * s ; crop px -> silhouette px: crop_to_sil ; then x2 for 32
    img_to_crop = np.array([[s, 0, -cand.origin[0] * s], [0, s, -cand.origin[1] * s], [0, 0, 1]])
    to_sil = np.vstack([crop_to_sil, [0, 0, 1]]) @ img_to_crop
    to_patch = np.diag([PATCH_SIZE / SILHOUETTE_SIZE, PATCH_SIZE / SILHOUETTE_SIZE, 1.0]) @ to_sil
    patch = cv2.warpAffine(
        grey, to_patch[:2], (PATCH_SIZE, PATCH_SIZE), flags=cv2.INTER_AREA, borderMode=cv2.BORDER_REPLICATE
    )
    return _HOG.compute(patch).ravel()


def _longest_circular_run(flags: np.ndarray) -> int:
    """Length of the longest run of True in a circular array."""
    if flags.all():
        return len(flags)
    if not flags.any():
        return 0
    start = int(np.argmin(flags))  # rotate so the array starts on a False: no run wraps around
    f = np.concatenate([np.roll(flags, -start), [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], f])))
    return int((edges[1::2] - edges[::2]).max()) if len(edges) >= 2 else 0


def _silhouette(clipped: np.ndarray, cx: float, cy: float, r: float, m: dict) -> tuple[np.ndarray, np.ndarray]:
    """The crop disc rotated so that its principal axis is vertical, mass centre below, 16x16,
    and the 2x3 map from crop pixels to silhouette pixels."""
    if m["m00"] <= 0:
        m = {"m00": 1.0, "mu11": 0.0, "mu20": 1.0, "mu02": 0.0, "m10": cx, "m01": cy}
    angle = 0.5 * math.degrees(math.atan2(2 * m["mu11"], m["mu20"] - m["mu02"]))
    mx, my = m["m10"] / m["m00"], m["m01"] / m["m00"]
    # turn the principal axis to vertical; then flip so the mass centre lies below the palm
    rot = cv2.getRotationMatrix2D((cx, cy), angle - 90.0, 1.0)
    vy = rot[1, 0] * mx + rot[1, 1] * my + rot[1, 2] - cy
    if vy < 0:
        rot = cv2.getRotationMatrix2D((cx, cy), angle + 90.0, 1.0)
    side = CROP_RADII * r
    fine = 4 * SILHOUETTE_SIZE  # warp to 64 x 64 (point sampling), then area-average to 16 x 16
    scale = fine / (2 * side)
    rot = rot * scale
    rot[0, 2] += fine / 2 - cx * scale
    rot[1, 2] += fine / 2 - cy * scale
    big = cv2.warpAffine(clipped.astype(np.float32), rot, (fine, fine), flags=cv2.INTER_LINEAR)
    to_sil = rot / 4.0  # crop px -> 16 x 16 silhouette px
    return cv2.resize(big, (SILHOUETTE_SIZE, SILHOUETTE_SIZE), interpolation=cv2.INTER_AREA), to_sil
