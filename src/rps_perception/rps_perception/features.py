"""Shape features of a hand candidate, in units of its palm radius R.

Rock, paper and scissors differ in how many fingers leave the palm, so the features count
what crosses circles around the palm centre (a finger is a run of skin on a ring), describe the
outline's extent in every direction (rotation-invariant Fourier magnitudes and quantiles), and
add classic region measures (solidity, convexity defects, Hu moments, holes) and gradient
histograms (HOG) of the grey image in two patches turned to the region's principal axis: one
over the whole crop (8 R across) and one over the inner 4 R at twice the resolution, where the
fingers' outlines and a fist's knuckles are drawn with 8 px per R instead of 4.  All of them are
invariant to the hand's size and position; all but the HOG to its rotation and to left versus
right (HOG_MIRROR maps the HOG of a patch to that of its mirror image).  (A 16x16 silhouette
block was dropped: without it accuracy was the same, 0.821 against 0.816, and 256 fewer inputs
make the ELM twice as fast.)

The ring and ray sampling runs in numba (one pass over 1500 samples instead of a dozen numpy
calls), bit-identical to numpy; so does the profile's Fourier spectrum (a direct sum, equal to
numpy's FFT to rounding).
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np
from numba import njit

from rps_perception import image_kernels as K
from rps_perception.hand_finder import CROP_RADII, Candidate

RING_RADII = np.linspace(1.2, 3.6, 13)  # in R: from just outside the palm to past the fingertips
RING_SAMPLES = 120  # points per ring (a finger of width 0.4 R at 3 R covers about 2.5 of them)
RAY_ANGLES = 64  # rays of the angular extent profile
RAY_STEPS = np.linspace(0.5, CROP_RADII, 36)  # sample radii along a ray, in R
FOURIER_TERMS = 12
FRAME_SIZE = 16  # the patch frame: 16 units over [-4 R, 4 R]^2 (the HOG patch is 2x this)

_ring_theta = np.linspace(0.0, 2 * math.pi, RING_SAMPLES, endpoint=False)
_RING_DX = np.cos(_ring_theta)[None, :] * RING_RADII[:, None]
_RING_DY = np.sin(_ring_theta)[None, :] * RING_RADII[:, None]
_ray_theta = np.linspace(0.0, 2 * math.pi, RAY_ANGLES, endpoint=False)
_RAY_DX = np.cos(_ray_theta)[:, None] * RAY_STEPS[None, :]
_RAY_DY = np.sin(_ray_theta)[:, None] * RAY_STEPS[None, :]
_RING_AT_2 = int(np.argmin(np.abs(RING_RADII - 2.0)))  # the rings the finger counts are read on
_RING_AT_2_6 = int(np.argmin(np.abs(RING_RADII - 2.6)))
_DFT_ANGLE = 2 * math.pi * np.outer(np.arange(FOURIER_TERMS + 1), np.arange(RAY_ANGLES)) / RAY_ANGLES
_DFT_COS, _DFT_SIN = np.cos(_DFT_ANGLE), np.sin(_DFT_ANGLE)  # the first terms of a 64-point DFT
_QUANTILE_INDEX = np.minimum((np.array([0.10, 0.25, 0.50, 0.75, 0.90, 1.0]) * RAY_ANGLES).astype(int), RAY_ANGLES - 1)


PATCH_SIZE = 32  # grey-level patch over [-4 R, 4 R]^2, same orientation as the silhouette
# gradient histograms of the patch: the edges of fingers show even where the skin mask has
# merged the hand with a skin-coloured background
INNER_HALF_WIDTH = CROP_RADII / 2  # in R: the inner patch covers [-2 R, 2 R]^2 (palm and finger
#   roots) in the same 32 px, so at 8 px per R: the middle of one 64 px warp whose area-averaged
#   half is the outer patch (turned_patches); the width that reads best (docs/skin_constants.md)
_HOG = cv2.HOGDescriptor((PATCH_SIZE, PATCH_SIZE), (16, 16), (8, 8), (8, 8), 9)
_HOG_STRIDE = (PATCH_SIZE, PATCH_SIZE)  # both patches side by side in one call: two windows


def _feature_names() -> list[str]:
    names = [f"ring_runs_{r:.1f}" for r in RING_RADII] + [f"ring_cover_{r:.1f}" for r in RING_RADII]
    names += ["extent_mean"] + [f"extent_fourier_{k}" for k in range(1, FOURIER_TERMS + 1)]
    names += [f"extent_q{q}" for q in (10, 25, 50, 75, 90, 100)]  # order statistics of the profile
    names += ["fingers_2r", "fingers_2_6r", "widest_gap"]
    names += ["area_r2", "solidity", "compactness", "defects_05", "defects_10", "defect_depth_max",
              "hole_fraction", "holes", "touches_border", "elongation", "beyond_crop", "radius_frac"]  # fmt: skip
    names += [f"hu_{i}" for i in range(7)]
    names += [f"hog_{i}" for i in range(_HOG.getDescriptorSize())]
    names += [f"inner_hog_{i}" for i in range(_HOG.getDescriptorSize())]
    return names


def hog_mirror(hog: cv2.HOGDescriptor = _HOG) -> tuple[int, ...]:
    """The HOG of a patch's left-right mirror image as a permutation of its own: value ``i`` of
    the mirror's HOG is value ``hog_mirror()[i]`` of the patch's.  OpenCV lays the descriptor out
    block by block, blocks and the cells in a block in column-major order, then the orientation
    bins; a left-right flip takes block column x to the last but x, cell column x to the last but
    x, and an unsigned gradient angle t to 180 - t, which is bin k to bin nbins - 1 - k (the bin
    centres are at (k + 1/2) 180 / nbins).  Exact for a HOG without a Gaussian block window;
    OpenCV's window is centred half a pixel off its block, so with it (as here) the mirror's HOG
    differs a little (a median of 0.014 per value on random patches, where values reach 0.2+):
    the committee only needs a map between hands and their mirror images, and uses this one."""
    (win_w, win_h), (block_w, block_h) = hog.winSize, hog.blockSize
    blocks_x = (win_w - block_w) // hog.blockStride[0] + 1
    blocks_y = (win_h - block_h) // hog.blockStride[1] + 1
    cells_x, cells_y = block_w // hog.cellSize[0], block_h // hog.cellSize[1]
    bins = hog.nbins
    shape = (blocks_x, blocks_y, cells_x, cells_y, bins)  # the descriptor's order, outermost first
    index = np.arange(int(np.prod(shape))).reshape(shape)
    return tuple(int(i) for i in index[::-1, :, ::-1, :, ::-1].ravel())


HOG_MIRROR = hog_mirror()  # for each of the two HOG blocks of the features (outer and inner patch)
FEATURE_NAMES = tuple(_feature_names())
N_FEATURES = len(FEATURE_NAMES)
N_SHAPE_FEATURES = FEATURE_NAMES.index("hog_0")  # the shape measures come first, the HOG after them,
N_OUTER_FEATURES = FEATURE_NAMES.index("inner_hog_0")  # then the inner patch's HOG


@njit(cache=True, nogil=True)
def _mask_profile(mask: np.ndarray, cx: float, cy: float, r: float, ring_dx: np.ndarray, ring_dy: np.ndarray,
                  ray_dx: np.ndarray, ray_dy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Skin runs and coverage on each ring, and the index of the last contiguous skin sample on
    each ray (-1: the ray starts outside), for a 0/1 mask sampled at the nearest pixel."""
    h, w = mask.shape
    n_rings, n_ring = ring_dx.shape
    runs = np.zeros(n_rings)
    cover = np.zeros(n_rings)
    ring = np.zeros(n_ring, np.uint8)
    for i in range(n_rings):
        for j in range(n_ring):
            x = int(np.rint(cx + ring_dx[i, j] * r))
            y = int(np.rint(cy + ring_dy[i, j] * r))
            ring[j] = mask[y, x] if 0 <= x < w and 0 <= y < h else 0
        n_on = 0
        starts = 0
        for j in range(n_ring):
            n_on += ring[j]
            starts += ring[j] == 1 and ring[j - 1] == 0  # j - 1 = -1 wraps to the last sample
        runs[i] = 0.0 if n_on == n_ring else starts  # a closed ring (a face, a wall) has no runs
        cover[i] = n_on / n_ring
    n_rays, n_steps = ray_dx.shape
    last = np.full(n_rays, -1, np.int64)
    for i in range(n_rays):
        for j in range(n_steps):
            x = int(np.rint(cx + ray_dx[i, j] * r))
            y = int(np.rint(cy + ray_dy[i, j] * r))
            if not (0 <= x < w and 0 <= y < h and mask[y, x]):
                break
            last[i] = j
    return runs, cover, last


@njit(cache=True, nogil=True)
def _spectrum(values: np.ndarray, cos: np.ndarray, sin: np.ndarray) -> np.ndarray:
    """Magnitudes of the first ``len(cos)`` terms of the discrete Fourier transform of ``values``
    (what ``abs(np.fft.rfft(values))[:len(cos)]`` gives, to rounding: for 13 of 33 terms of a
    64-point profile a direct sum is cheaper than numpy's FFT call)."""
    out = np.empty(cos.shape[0])
    for k in range(cos.shape[0]):
        re = 0.0
        im = 0.0
        for j in range(values.shape[0]):
            re += values[j] * cos[k, j]
            im -= values[j] * sin[k, j]
        out[k] = math.sqrt(re * re + im * im)
    return out


@njit(cache=True, nogil=True)
def _profile_block(mask: np.ndarray, cx: float, cy: float, r: float, ring_dx: np.ndarray, ring_dy: np.ndarray,
                   ray_dx: np.ndarray, ray_dy: np.ndarray, ray_steps: np.ndarray, dft_cos: np.ndarray,
                   dft_sin: np.ndarray, quantile_index: np.ndarray, ring_a: int,
                   ring_b: int) -> np.ndarray:  # fmt: skip
    """The ring and extent-profile features in their order (runs, cover, mean extent, Fourier
    terms, order statistics, finger counts on two rings, widest gap): one compiled call."""
    runs, cover, last = _mask_profile(mask, cx, cy, r, ring_dx, ring_dy, ray_dx, ray_dy)
    extent = np.empty(last.shape[0])
    for i in range(last.shape[0]):
        extent[i] = ray_steps[max(last[i], 0)] * (last[i] >= 0)
    spec = _spectrum(extent, dft_cos, dft_sin)
    n_rings, n_terms, n_q = runs.shape[0], spec.shape[0] - 1, quantile_index.shape[0]
    out = np.empty(2 * n_rings + 1 + n_terms + n_q + 3)
    out[:n_rings] = runs
    out[n_rings : 2 * n_rings] = cover
    k = 2 * n_rings
    out[k] = spec[0] / extent.shape[0]
    out[k + 1 : k + 1 + n_terms] = spec[1:] / max(spec[0], 1e-6)
    k += 1 + n_terms
    out[k : k + n_q] = np.sort(extent)[quantile_index]
    k += n_q
    out[k], out[k + 1] = runs[ring_a], runs[ring_b]
    out[k + 2] = _longest_circular_run(extent < 1.5) / extent.shape[0]
    return out


def _profile_features(mask: np.ndarray, cx: float, cy: float, r: float) -> np.ndarray:
    return _profile_block(mask, cx, cy, r, _RING_DX, _RING_DY, _RAY_DX, _RAY_DY, RAY_STEPS, _DFT_COS, _DFT_SIN,
                          _QUANTILE_INDEX, _RING_AT_2, _RING_AT_2_6)  # fmt: skip


def candidate_features(cand: Candidate, grey: np.ndarray) -> np.ndarray:
    """The feature vector (float32, len N_FEATURES) of one candidate of the (H, W) uint8 frame ``grey``:
    its shape measures, then the HOG of its two grey patches."""
    shape, moments = shape_features(cand, grey.shape)
    return np.concatenate([shape, appearance_features(cand, grey, moments)])


def shape_features(cand: Candidate, image_shape: tuple[int, ...]) -> tuple[np.ndarray, dict]:
    """The N_SHAPE_FEATURES shape measures of a candidate (float32) in a frame of ``image_shape``,
    and the moments of its region within the crop disc (what :func:`appearance_features` turns by)."""
    (cx, cy), r = cand.centre, cand.radius
    disc_r = int(round(CROP_RADII * r))
    vector, moments = _shape_block(
        cand.mask, cand.holes, cx, cy, r, int(round(cx)), int(round(cy)), disc_r, _disc(disc_r), cand.hole_px,
        cand.mask_px, cand.touches_border, float(cand.area), cand.scale, float(max(image_shape)),
    )  # fmt: skip
    return vector, dict(zip(_MOMENT_NAMES, moments.tolist(), strict=True))


@njit(cache=True, nogil=True)
def _shape_block(mask: np.ndarray, holes: np.ndarray, cx: float, cy: float, r: float, icx: int, icy: int,
                 disc_r: int, disc: np.ndarray, hole_px: int, mask_px: int, touches_border: bool,
                 cand_area: float, scale: float, image_side: float) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The shape measures (float32) and the disc region's moments of a candidate, in one compiled
    call (one dispatch instead of four kernels' and a dozen Python steps'): the ring and profile
    block about (cx, cy) and radius ``r``; then, of the mask within the crop disc (``disc`` of
    ``disc_r`` about the rounded centre ``icx, icy``), area over the palm's, solidity, outline
    length squared over 4 pi area, defects deeper than 0.5 R and 1 R and the deepest, then the
    holes' share and count (up to 5), whether the region leaves the image, its elongation, the
    share of it within the disc, the palm radius over the image's longer side (``image_side``),
    then the Hu moments."""
    profile = _profile_block(mask, cx, cy, r, _RING_DX, _RING_DY, _RAY_DX, _RAY_DY, RAY_STEPS, _DFT_COS, _DFT_SIN,
                             _QUANTILE_INDEX, _RING_AT_2, _RING_AT_2_6)  # fmt: skip
    # region measures inside the crop disc: its moments and the outline of its largest part
    moments, hu, contour, perimeter = _disc_region(mask, icx, icy, disc_r, disc, _STEP_X, _STEP_Y)
    m00, mu20, mu11, mu02 = moments[0], moments[3], moments[4], moments[5]
    area = m00  # the pixel count of a binary image
    hull_area, d05, d10, dmax = 1.0, 0.0, 0.0, 0.0
    if contour.shape[0] >= 5:
        hull_area, d05, d10, dmax = _hull_measures(contour, r)
        hull_area = max(hull_area, 1.0)
    else:
        perimeter = 1.0
    n_holes = K.count_parts(holes) if hole_px else 0
    elong = 1.0
    if m00 > 0:
        mu20, mu02, mu11 = mu20 / m00, mu02 / m00, mu11 / m00
        common = math.sqrt(max((mu20 - mu02) ** 2 + 4 * mu11**2, 0.0))
        lam1, lam2 = (mu20 + mu02 + common) / 2, (mu20 + mu02 - common) / 2
        elong = math.sqrt(max(lam2, 1e-9) / max(lam1, 1e-9))
    region = np.empty(12)
    region[0] = area / (math.pi * r * r)
    region[1] = area / hull_area
    region[2] = perimeter**2 / (4 * math.pi * max(area, 1.0))
    region[3], region[4], region[5] = d05, d10, dmax
    region[6] = hole_px / max(mask_px, 1)
    region[7] = float(min(n_holes, 5))
    region[8] = 1.0 if touches_border else 0.0
    region[9] = elong
    region[10] = cand_area * scale**2 / max(area, 1.0)
    region[11] = r / scale / image_side
    return _shape_vector(profile, region, hu), moments


@functools.lru_cache(maxsize=128)
def _disc(radius: int) -> np.ndarray:
    """The filled circle cv2.circle draws of ``radius`` about the centre of a (2 radius + 1)^2 uint8 patch."""
    disc = np.zeros((2 * radius + 1, 2 * radius + 1), np.uint8)
    cv2.circle(disc, (radius, radius), radius, 1, -1)
    disc.setflags(write=False)
    return disc


_STEP_X = np.array([1, 1, 0, -1, -1, -1, 0, 1], np.int64)  # OpenCV's chain-code directions: 0 =
_STEP_Y = np.array([0, -1, -1, -1, 0, 1, 1, 1], np.int64)  #   right, then counter-clockwise on screen
_MOMENT_NAMES = ("m00", "m10", "m01", "mu20", "mu11", "mu02")  # the moments _disc_region returns


@njit(cache=True, nogil=True)
def _disc_region(mask: np.ndarray, cx: int, cy: int, radius: int, disc: np.ndarray, step_x: np.ndarray,
                 step_y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:  # fmt: skip
    """What the shape measures need of the 0/1 ``mask`` within the filled circle ``disc``
    (:func:`_disc`, of ``radius`` about (cx, cy)), in one compiled pass and no frame-sized images:
    its moments (m00, m10, m01, mu20, mu11, mu02), its seven Hu moments, the outline (n, 2) of its
    largest part and that outline's length.  The same values, to the bit on every rendered
    candidate and on random masks (tested), as laying the circle over the mask and calling
    cv2.moments (binary), cv2.HuMoments, cv2.findContours (RETR_EXTERNAL, CHAIN_APPROX_NONE),
    the largest by cv2.contourArea and cv2.arcLength: those cost 50 us a candidate, this 14.

    The raw moments are integer sums (exact in float64), made central and normalised as OpenCV
    does; each part's outer border is followed as OpenCV's border following (Suzuki and Abe)
    follows it, from its first pixel in row order; the clipped region has no holes (a filled
    region cut by a disc), so every part has only that border."""
    h, w = mask.shape
    img = np.zeros((h, w), np.uint8)  # the clipped region: 1 = skin inside the disc, 2 = traced
    m00 = m10 = m01 = m20 = m11 = m02 = m30 = m21 = m12 = m03 = 0.0
    y_lo, y_hi = max(cy - radius, 0), min(cy + radius + 1, h)
    x_lo, x_hi = max(cx - radius, 0), min(cx + radius + 1, w)
    for y in range(y_lo, y_hi):
        row = 0.0
        rx = rxx = rxxx = 0.0
        for x in range(x_lo, x_hi):
            if mask[y, x] != 0 and disc[y - cy + radius, x - cx + radius] != 0:
                img[y, x] = 1
                fx = float(x)
                row += 1.0
                rx += fx
                rxx += fx * fx
                rxxx += fx * fx * fx
        if row > 0:
            fy = float(y)
            m00 += row
            m10 += rx
            m01 += row * fy
            m20 += rxx
            m11 += rx * fy
            m02 += row * fy * fy
            m30 += rxxx
            m21 += rxx * fy
            m12 += rx * fy * fy
            m03 += row * fy * fy * fy
    mcx = mcy = inv_m00 = 0.0
    if abs(m00) > 2.220446049250313e-16:
        inv_m00 = 1.0 / m00
        mcx = m10 * inv_m00
        mcy = m01 * inv_m00
    mu20 = m20 - m10 * mcx
    mu11 = m11 - m10 * mcy
    mu02 = m02 - m01 * mcy
    mu30 = m30 - mcx * (3 * mu20 + mcx * m10)
    mu21 = m21 - mcx * (2 * mu11 + mcx * m01) - mcy * mu20
    mu12 = m12 - mcy * (2 * mu11 + mcy * m10) - mcx * mu02
    mu03 = m03 - mcy * (3 * mu02 + mcy * m01)
    inv_sqrt_m00 = math.sqrt(abs(inv_m00))
    s2 = inv_m00 * inv_m00
    s3 = s2 * inv_sqrt_m00
    nu20, nu11, nu02 = mu20 * s2, mu11 * s2, mu02 * s2
    nu30, nu21, nu12, nu03 = mu30 * s3, mu21 * s3, mu12 * s3, mu03 * s3
    hu = np.empty(7)
    t0 = nu30 + nu12
    t1 = nu21 + nu03
    q0 = t0 * t0
    q1 = t1 * t1
    n4 = 4 * nu11
    s = nu20 + nu02
    d = nu20 - nu02
    hu[0] = s
    hu[1] = d * d + n4 * nu11
    hu[3] = q0 + q1
    hu[5] = d * (q0 - q1) + n4 * t0 * t1
    t0 *= q0 - 3 * q1
    t1 *= 3 * q0 - q1
    q0 = nu30 - 3 * nu12
    q1 = 3 * nu21 - nu03
    hu[2] = q0 * q0 + q1 * q1
    hu[4] = q0 * t0 + q1 * t1
    hu[6] = q1 * t0 - q0 * t1
    moments = np.array([m00, m10, m01, mu20, mu11, mu02])
    # the outer borders of the clipped region's 8-connected parts, traced as findContours
    # (RETR_EXTERNAL, CHAIN_APPROX_NONE) traces them; the largest by polygon area is kept (the
    # last found of equal ones: OpenCV lists them last found first, and max keeps the first)
    cap = 8 * int(m00) + 8
    pts = np.empty((cap, 2), np.int32)
    best = np.empty((0, 2), np.int32)
    best_area = -1.0
    for y0 in range(y_lo, y_hi):
        for x0 in range(x_lo, x_hi):
            if img[y0, x0] != 1 or (x0 > 0 and img[y0, x0 - 1] != 0):
                continue
            n = 0
            s = 4
            found = False
            for _ in range(8):
                s = (s - 1) & 7
                yy, xx = y0 + step_y[s], x0 + step_x[s]
                if 0 <= yy < h and 0 <= xx < w and img[yy, xx] != 0:
                    found = True
                    break
                if s == 4:
                    break
            if not found:
                img[y0, x0] = 2
                pts[0, 0], pts[0, 1] = x0, y0
                n = 1
            else:
                y1, x1 = y0 + step_y[s], x0 + step_x[s]
                y3, x3 = y0, x0
                while True:
                    while True:
                        s += 1
                        y4, x4 = y3 + step_y[s & 7], x3 + step_x[s & 7]
                        if 0 <= y4 < h and 0 <= x4 < w and img[y4, x4] != 0:
                            break
                    s &= 7
                    img[y3, x3] = 2
                    pts[n, 0], pts[n, 1] = x3, y3
                    n += 1
                    if y4 == y0 and x4 == x0 and y3 == y1 and x3 == x1:
                        break
                    y3, x3 = y4, x4
                    s = (s + 4) & 7
            area = 0.0
            px, py = float(pts[n - 1, 0]), float(pts[n - 1, 1])
            for i in range(n):
                qx, qy = float(pts[i, 0]), float(pts[i, 1])
                area += px * qy - py * qx
                px, py = qx, qy
            area = abs(area * 0.5)
            if area >= best_area:
                best_area = area
                best = pts[:n].copy()
    perimeter = 0.0
    nb = best.shape[0]
    if nb > 1:
        px, py = best[nb - 1, 0], best[nb - 1, 1]
        for i in range(nb):
            dx, dy = np.float32(best[i, 0] - px), np.float32(best[i, 1] - py)
            perimeter += np.sqrt(dx * dx + dy * dy)
            px, py = best[i, 0], best[i, 1]
    return moments, hu, best, perimeter


@njit(cache=True, nogil=True)
def _xy_order(points: np.ndarray) -> np.ndarray:
    """The indices of (n, 2) int ``points`` sorted by x, then y, then index: what
    ``np.argsort`` of the keys ``(x * 65536 + y) * n + i`` gives (tested), by two stable counting
    sorts (y, then x) over the points' small coordinate range, in a third of its time."""
    n = points.shape[0]
    order = np.empty(n, np.int64)
    if n == 0:
        return order
    x0, x1 = points[:, 0].min(), points[:, 0].max()
    y0, y1 = points[:, 1].min(), points[:, 1].max()
    by_y = np.empty(n, np.int64)
    count = np.zeros(max(x1 - x0, y1 - y0) + 2, np.int64)
    for i in range(n):
        count[points[i, 1] - y0 + 1] += 1
    for v in range(1, y1 - y0 + 2):
        count[v] += count[v - 1]
    for i in range(n):  # stable: equal y keep the index order
        v = points[i, 1] - y0
        by_y[count[v]] = i
        count[v] += 1
    count[:] = 0
    for i in range(n):
        count[points[i, 0] - x0 + 1] += 1
    for v in range(1, x1 - x0 + 2):
        count[v] += count[v - 1]
    for k in range(n):  # stable: equal x keep the (y, index) order
        i = by_y[k]
        v = points[i, 0] - x0
        order[count[v]] = i
        count[v] += 1
    return order


@njit(cache=True, nogil=True)
def _hull_measures(points: np.ndarray, r: float) -> tuple[float, float, float, float]:
    """(hull area, defects deeper than 0.5 R, than 1 R, the deepest in R) of a closed outline's
    (n, 2) int ``points``: its convex hull (Andrew's monotone chain, no collinear vertices) and,
    between each two hull vertices in the outline's order, the point farthest from the hull edge,
    its depth rounded to 1/256 px.

    What cv2.convexHull (indices) and cv2.convexityDefects give, in 10 us instead of 35, on every
    outline whose hull vertices are visited once (tested).  Where the outline passes a hull vertex
    twice (a pixel between two lobes), OpenCV's choice of index follows from its sort's order of
    equal points: its hull can run out of the outline's order, and then its area is wrong or
    convexityDefects raises ("not monotonous").  Here the last visit is the vertex, and the area
    is the hull polygon's in the chain's order (always the true hull's, tested): on 2277 rendered
    candidates the shape measures differed from OpenCV's on 17 (0.75 %), in the three defect
    values only, 14 of them candidates OpenCV could not measure at all."""
    n = points.shape[0]
    order = _xy_order(points)  # by (x, y), then by position along the outline
    uniq = np.empty(n, np.int64)  # one index per point: its last visit
    m = 0
    for k in range(n):
        i = order[k]
        if m > 0 and points[uniq[m - 1], 0] == points[i, 0] and points[uniq[m - 1], 1] == points[i, 1]:
            uniq[m - 1] = i
        else:
            uniq[m] = i
            m += 1
    hull = np.empty(2 * m + 1, np.int64)
    k = 0
    bottom = 2
    for t in range(2 * m - 1):  # the lower chain, left to right, then the upper one back
        if t == m:
            bottom = k + 1  # the upper chain pops none of the lower one's points
        i = uniq[t] if t < m else uniq[2 * m - 2 - t]
        while k >= bottom:
            a, b = hull[k - 2], hull[k - 1]
            turn = (points[b, 0] - points[a, 0]) * (points[i, 1] - points[a, 1]) - (
                points[b, 1] - points[a, 1]) * (points[i, 0] - points[a, 0])  # fmt: skip
            if turn > 0:
                break
            k -= 1
        hull[k] = i
        k += 1
    n_hull = k - 1 if m > 1 else 1  # the chain ends where it began
    area = 0.0  # of the hull polygon, in the chain's order
    px, py = float(points[hull[n_hull - 1], 0]), float(points[hull[n_hull - 1], 1])
    for t in range(n_hull):
        x, y = float(points[hull[t], 0]), float(points[hull[t], 1])
        area += px * y - py * x
        px, py = x, y
    vertices = np.sort(hull[:n_hull])  # in the outline's order
    d05 = d10 = dmax = 0.0
    for t in range(n_hull):
        start, end = vertices[t], vertices[(t + 1) % n_hull]
        x0, y0 = float(points[start, 0]), float(points[start, 1])
        dx0, dy0 = float(points[end, 0]) - x0, float(points[end, 1]) - y0
        scale = 0.0 if dx0 == 0 and dy0 == 0 else 1.0 / math.sqrt(dx0 * dx0 + dy0 * dy0)
        depth = 0.0
        j = start + 1 if start + 1 < n else 0
        while j != end:
            depth = max(depth, abs(-dy0 * (points[j, 0] - x0) + dx0 * (points[j, 1] - y0)) * scale)
            j = j + 1 if j + 1 < n else 0
        if depth > 0:  # a defect: some point off the edge
            d = np.rint(depth * 256) / 256.0 / r
            d05 += d > 0.5
            d10 += d > 1.0
            dmax = max(dmax, d)
    return abs(area * 0.5), d05, d10, dmax


@njit(cache=True, nogil=True)
def _shape_vector(profile: np.ndarray, region: np.ndarray, hu: np.ndarray) -> np.ndarray:
    """The shape measures in their order, float32: the profile block, the region measures and
    the Hu moments on a log scale (-sign * log10 |hu| / 10)."""
    out = np.empty(profile.shape[0] + region.shape[0] + hu.shape[0], np.float32)
    out[: profile.shape[0]] = profile
    k = profile.shape[0]
    out[k : k + region.shape[0]] = region
    k += region.shape[0]
    for i in range(hu.shape[0]):
        sign = 1.0 if hu[i] > 0 else (-1.0 if hu[i] < 0 else 0.0)
        out[k + i] = -sign * math.log10(abs(hu[i]) + 1e-30) / 10.0
    return out


def appearance_features(cand: Candidate, grey: np.ndarray, moments: dict) -> np.ndarray:
    """The HOG of the outer and the inner grey patch of a candidate (float32, N_FEATURES -
    N_SHAPE_FEATURES values), turned by the ``moments`` :func:`shape_features` gave."""
    rot = orientation(cand.centre[0], cand.centre[1], cand.radius, moments)
    return _HOG.compute(turned_patches(grey, cand, rot), _HOG_STRIDE).ravel()


def turned_patches(grey: np.ndarray, cand: Candidate, crop_to_frame: np.ndarray) -> np.ndarray:
    """The outer patch ([-4 R, 4 R]^2 at 4 px per R) and the inner one ([-2 R, 2 R]^2 at 8 px per R)
    side by side, (PATCH_SIZE, 2 PATCH_SIZE): one warp at the inner patch's resolution, of which the
    outer patch is the area-averaged half and the inner one the middle."""
    return _patch_pair(grey, _to_patch(cand, crop_to_frame, CROP_RADII, 2 * PATCH_SIZE), PATCH_SIZE)


def turned_patch(grey: np.ndarray, cand: Candidate, crop_to_frame: np.ndarray, half_width: float,
                 size: int = PATCH_SIZE) -> np.ndarray:  # fmt: skip
    """The grey frame over [-half_width R, half_width R]^2 about the palm, in the turned frame of
    :func:`orientation` (``crop_to_frame``), sampled to size x size (bilinear, the frame's edge
    replicated: what cv2.warpAffine gives)."""
    return K.warp_linear(grey, _to_patch(cand, crop_to_frame, half_width, size), size)


def _to_patch(cand: Candidate, crop_to_frame: np.ndarray, half_width: float, size: int) -> np.ndarray:
    """The 2x3 map from frame pixels to the pixels of a size x size patch over [-half_width R,
    half_width R]^2 in the turned frame."""
    # image px -> crop px: (p - origin) * s ; crop px -> frame units (centre FRAME_SIZE / 2):
    # crop_to_frame ; frame units -> patch px: (u - FRAME_SIZE / 2) * k + size / 2
    # (the 2x3 product written out: a dozen scalar products instead of four small numpy calls)
    s, k = cand.scale, size / FRAME_SIZE * CROP_RADII / half_width
    ox, oy = -cand.origin[0] * s, -cand.origin[1] * s
    shift = size / 2 - k * FRAME_SIZE / 2
    (a, b, c), (d, e, f) = crop_to_frame.tolist()
    return np.array([
        [k * (a * s), k * (b * s), k * (a * ox + b * oy + c) + shift],
        [k * (d * s), k * (e * s), k * (d * ox + e * oy + f) + shift],
    ])  # fmt: skip


@njit(cache=True, nogil=True)
def _patch_pair(src: np.ndarray, m: np.ndarray, half: int) -> np.ndarray:
    """(half, 2 half): the 2 half x 2 half warp of :func:`image_kernels.warp_linear` averaged over 2x2 (as
    cv2.resize's area average halves it: the rounded mean), then its middle half x half."""
    fine = K.warp_linear(src, m, 2 * half)
    out = np.empty((half, 2 * half), np.uint8)
    q = half // 2
    for y in range(half):
        for x in range(half):
            s = (np.int32(fine[2 * y, 2 * x]) + np.int32(fine[2 * y, 2 * x + 1]) + np.int32(fine[2 * y + 1, 2 * x])
                 + np.int32(fine[2 * y + 1, 2 * x + 1]))  # fmt: skip
            out[y, x] = (s + 2) >> 2
            out[y, half + x] = fine[q + y, q + x]
    return out


@njit(cache=True, nogil=True)
def _longest_circular_run(flags: np.ndarray) -> int:
    """Length of the longest run of True in a circular array."""
    n = len(flags)
    start = -1
    for i in range(n):
        if not flags[i]:
            start = i
            break
    if start < 0:
        return n
    best = 0
    run = 0
    for k in range(1, n + 1):  # from just after a False, so no run wraps around the end
        if flags[(start + k) % n]:
            run += 1
            best = max(best, run)
        else:
            run = 0
    return best


def orientation(cx: float, cy: float, r: float, m: dict) -> np.ndarray:
    """The 2x3 map from crop pixels to a 16x16 frame over [-4 R, 4 R]^2 about the palm, turned so
    that the region's principal axis is vertical with its mass centre below the palm."""
    if m["m00"] <= 0:
        m = {"m00": 1.0, "mu11": 0.0, "mu20": 1.0, "mu02": 0.0, "m10": cx, "m01": cy}
    angle = 0.5 * math.degrees(math.atan2(2 * m["mu11"], m["mu20"] - m["mu02"]))
    mx, my = m["m10"] / m["m00"], m["m01"] / m["m00"]
    # a turn by (angle - 90) degrees about the palm (cv2.getRotationMatrix2D's convention), and by
    # another 180 if that leaves the mass centre above the palm
    a = math.radians(angle - 90.0)
    ca, sa = math.cos(a), math.sin(a)
    if -sa * (mx - cx) + ca * (my - cy) < 0:
        ca, sa = -ca, -sa
    scale = FRAME_SIZE / (2 * CROP_RADII * r)
    return np.array([
        [ca * scale, sa * scale, FRAME_SIZE / 2 - (ca * cx + sa * cy) * scale],
        [-sa * scale, ca * scale, FRAME_SIZE / 2 - (-sa * cx + ca * cy) * scale],
    ])  # fmt: skip


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the sampling kernels now, so that the first frame
    with a hand is not the one that pays for it."""
    mask = np.ones((8, 8), np.uint8)
    _profile_features(mask, 4.0, 4.0, 1.0)  # compiles the kernels it calls with it
    _hull_measures(np.array([[0, 0], [0, 4], [4, 4], [4, 0], [2, 1]], np.int32), 1.0)
    _shape_vector(np.zeros(3), np.zeros(2), np.ones(7))
    _disc_region(mask, 4, 4, 2, _disc(2), _STEP_X, _STEP_Y)
    _shape_block(mask, mask, 4.0, 4.0, 1.0, 4, 4, 4, _disc(4), 1, 64, False, 64.0, 1.0, 160.0)
    _patch_pair(mask, np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), 4)
