"""Finding hand candidates in a skin mask and normalising each one.

Every connected skin region large enough is a candidate; which one is the hand (and not the
face, a skin-coloured wall or a bare arm) is decided by the classifier, which was trained to
answer "none" for those.  A large region may be a hand merged with a skin-coloured surface
behind it, so it is also split into its dominant colours (SPLIT_CLUSTERS) and the parts become
candidates: ``skin_regions`` finds the regions, ``region_candidates`` and
``colour_part_candidates`` make the two kinds of candidate (the classifier makes the second
only when the first holds no clear hand), ``find_candidates`` makes both.

Each candidate is normalised around its palm: the centre of the largest inscribed circle (the
maximum of the distance transform; the palm is the widest part of a hand and forearm) and that
circle's radius ``R``, the scale unit of every feature.  A region that leaves the image (a hand
on its forearm) takes instead a wide point far from where it leaves (PALM_TIE), and keeps the
widest point as its ``other_palm``: the classifier reads the region about both and keeps the
palm it finds more hand-like.  Regions larger than ``MAX_CROP`` px are shrunk first: the
features are in units of R, so they do not need more resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np
from numba import njit

from rps_perception import image_kernels as K
from rps_perception.graph_segments import segment_mask
from rps_perception.kmeans import kmeans_pp

CROP_RADII = 4.0  # features look at the region within 4 palm radii of the palm centre:
#   an extended middle finger ends at about 3.3 R, so this holds a whole hand and drops most
#   of a forearm, a sleeve or the rest of a wall
MAX_CROP = 96  # px: longest side of a region's crop after shrinking (speed; features use R units)
SPLIT_MIN_AREA = 600  # px (at the half resolution the classifier works at, 2400 camera px):
#   regions this large are also split by colour (a hand before a wall)
MAX_SPLIT_PARTS = 5  # colour-split parts kept as candidates (the largest ones; docs/skin_constants.md)
SPLIT_CLUSTERS = 3  # a hand, the surface behind it and a third object often merge into one region
SPLIT_LUMA_WEIGHT = 0.4  # shading changes luminance across a hand; colour tells hand from wall better
SPLIT_MEDIAN_PX = 3  # the region's colours are median-filtered over this square before they are
#   clustered (0 or 1: not): camera noise scatters single pixels into the wall's cluster and the
#   opening then cuts the hand apart; a median keeps edges (docs/skin_constants.md)
SPLIT_SAMPLE = 200  # pixels k-means is fitted on (every n-th of the region), the rest assigned to the
#   nearest centre: three colour centres are fixed by a few hundred pixels (docs/skin_constants.md)
SPLIT_MIN_DISTANCE = 12.0  # YCrCb units between the farthest colour centres for a split to count
SPLIT_MAX_SHARE = 0.9  # a part with this share of its region or more is the region again: skipped
SEGMENT_EIGHT = False  # graph segmentation joins each pixel to its 4 neighbours (True: 8): half the
#   edges, and as accurate (docs/skin_constants.md)
SEGMENT_K = 1000.0  # graph segmentation (segment_regions): Felzenszwalb & Huttenlocher's k, in colour
#   units times pixels (larger: larger segments; docs/skin_constants.md)
SEGMENT_MIN_PX = 20  # segments smaller than this (half-resolution px) are merged into a neighbour
SEGMENT_BLUR_SIGMA = 0.0  # px the frame is blurred before its edges are weighed (0: not): the authors'
#   0.8 is against noise, which the half-resolution frame has averaged out already (docs/skin_constants.md)


@dataclass
class Candidate:
    """One skin region, normalised around its palm (crop coordinates)."""

    mask: np.ndarray  # uint8 0/1, the region (holes filled) in a padded crop
    holes: np.ndarray  # uint8 0/1, its holes (non-skin inside: eyes and mouth of a face)
    centre: tuple[float, float]  # palm centre (x, y) in crop pixels
    radius: float  # palm radius R in crop pixels
    origin: tuple[int, int]  # image position (x, y) of crop pixel (0, 0)
    scale: float  # crop pixels per image pixel (<= 1)
    area: int  # pixels of the region in the image
    touches_border: bool  # reaches the edge of the image
    mask_px: int  # pixels of ``mask``
    hole_px: int  # pixels of ``holes``
    widest: tuple[float, float, float] | None = None  # (x, y, R) of the widest point, when the
    #   palm was moved off it (PALM_TIE) by more than PALM_OTHER_MIN_SEPARATION; else None

    def other_palm(self) -> Candidate | None:
        """The same region normalised about its widest point instead, if the palm was moved off
        it; None otherwise."""
        if self.widest is None:
            return None
        x, y, r = self.widest
        return replace(self, centre=(x, y), radius=max(r, 1.0), widest=None)

    @property
    def box(self) -> tuple[int, int, int, int]:
        """(x, y, w, h) of the region's crop in image pixels."""
        h, w = self.mask.shape
        return self.origin[0], self.origin[1], int(round(w / self.scale)), int(round(h / self.scale))


@dataclass
class Region:
    """One connected skin region, cut out of the mask (shrunk to at most MAX_CROP px)."""

    mask: np.ndarray  # uint8 0/1, the region in its (shrunk) bounding box
    origin: tuple[int, int]  # image position (x, y) of its bounding box
    box_size: tuple[int, int]  # (w, h) of its bounding box in the image
    scale: float  # crop pixels per image pixel (<= 1)
    area: int  # pixels of the region in the image
    sides: tuple[bool, bool, bool, bool]  # it reaches the image's left, top, right, bottom edge


def skin_regions(mask: np.ndarray, max_regions: int = 3, min_area: int = 120) -> list[Region]:
    """The ``max_regions`` largest connected regions of at least ``min_area`` pixels of a skin mask."""
    picked, stats = K.largest_components(_uint8_mask(mask), max_regions, min_area)
    return _regions_of(picked, stats)


def segment_regions(rgb: np.ndarray, mask: np.ndarray, max_regions: int, min_area: int) -> list[Region]:
    """The ``max_regions`` largest graph segments (:mod:`graph_segments`) of at least ``min_area``
    pixels of the regions of a skin mask large enough to be split (SPLIT_MIN_AREA; the three
    largest), cut along the colour edges of the (H, W, 3) uint8 ``rgb`` image the mask was made
    from (SEGMENT_K, SEGMENT_MIN_PX).  None when no region is that large (smaller ones are
    candidates as they are), and none that the segmentation leaves whole."""
    large, found = K.largest_components(_uint8_mask(mask), 3, SPLIT_MIN_AREA)
    if len(found) == 0:
        return []
    img = cv2.GaussianBlur(rgb, (0, 0), SEGMENT_BLUR_SIGMA) if SEGMENT_BLUR_SIGMA > 0 else rgb
    labels, stats, first = segment_mask(img.astype(np.float32), large, SEGMENT_K, SEGMENT_MIN_PX, SEGMENT_EIGHT)
    # a region the segmentation left whole is a candidate of the look that found it already
    of_region = large.ravel()[first]
    whole = np.bincount(of_region, minlength=len(found) + 1)[of_region] == 1
    order = [j for j in np.argsort(-stats[:, 4], kind="stable") if stats[j, 4] >= min_area and not whole[j]]
    order = order[:max_regions]
    number = np.zeros(len(stats) + 1, np.uint8)
    number[np.array(order, np.int64) + 1] = np.arange(1, len(order) + 1)
    return _regions_of(number[labels], stats[order])


def _uint8_mask(mask: np.ndarray) -> np.ndarray:
    """A mask as the uint8 the region kernels take (non-zero: inside)."""
    return mask if mask.dtype == np.uint8 else (mask > 0).astype(np.uint8)


def _regions_of(picked: np.ndarray, stats: np.ndarray) -> list[Region]:
    """Regions from an image of region numbers (1 .., 0 elsewhere) and each one's (x, y, w, h, area)."""
    h, w = picked.shape
    out: list[Region] = []
    for k, (x, y, bw, bh, area) in enumerate(np.asarray(stats).tolist(), start=1):
        s = min(1.0, MAX_CROP / max(bw, bh))
        region = (picked[y : y + bh, x : x + bw] == k).astype(np.uint8)
        if s < 1.0:
            size = (max(1, round(bw * s)), max(1, round(bh * s)))
            region = (cv2.resize(region * 255, size, interpolation=cv2.INTER_AREA) > 127).astype(np.uint8)
        out.append(Region(region, (x, y), (bw, bh), s, area, (x == 0, y == 0, x + bw == w, y + bh == h)))
    return out


def region_candidates(regions: list[Region]) -> list[Candidate]:
    """Each region normalised around its palm (regions with no pixel left after shrinking are dropped)."""
    out = [_candidate(r.mask, r.origin, r.scale, r.area, r.sides) for r in regions]
    return [c for c in out if c is not None]


def colour_part_candidates(regions: list[Region], rgb: np.ndarray, min_area: int) -> list[Candidate]:
    """The MAX_SPLIT_PARTS largest colour-split parts, over all regions of at least SPLIT_MIN_AREA
    pixels, of the (H, W, 3) uint8 ``rgb`` image the mask was made from, as candidates."""
    h, w = rgb.shape[:2]
    parts: list[tuple] = []  # (area, mask, origin, sides, scale)
    for r in regions:
        if r.area < SPLIT_MIN_AREA:
            continue
        (x, y), (bw, bh) = r.origin, r.box_size
        crop = rgb[y : y + bh, x : x + bw]
        if r.scale < 1.0:  # bilinear: 8 us where the area average at this ratio takes 90, and the
            #   colours are median-filtered and clustered after it (frame accuracy unchanged)
            crop = cv2.resize(crop, (r.mask.shape[1], r.mask.shape[0]), interpolation=cv2.INTER_LINEAR)
        parts += _split_by_colour(r.mask, crop, r.origin, r.scale, min_area, (w, h))
    parts.sort(key=lambda p: -p[0])  # only the largest parts over all regions are described
    out = [_candidate(sub, origin, s, area, sides) for area, sub, origin, sides, s in parts[:MAX_SPLIT_PARTS]]
    return [c for c in out if c is not None]


def find_candidates(mask: np.ndarray, max_candidates: int = 3, min_area: int = 120,
                    rgb: np.ndarray | None = None) -> list[Candidate]:  # fmt: skip
    """The ``max_candidates`` largest skin regions of at least ``min_area`` pixels, and, with
    ``rgb`` given, the largest colour-split parts of the large ones (up to MAX_SPLIT_PARTS more)."""
    regions = skin_regions(mask, max_candidates, min_area)
    out = region_candidates(regions)
    if rgb is not None:
        out += colour_part_candidates(regions, rgb, min_area)
    return out


PALM_TIE = 0.8  # inscribed circles at least this share of the largest count as palm candidates;
#   of those, the one farthest from where the region leaves the image is the palm: a forearm
#   is often as wide as the palm, but it is the hand that is at the free end
PALM_OTHER_MIN_SEPARATION = 0.5  # in R (the larger of the two): a palm moved off the widest point
#   by more than this keeps the widest point as its other palm (Candidate.other_palm), since the
#   free-end rule above is wrong for some hands (docs/skin_constants.md)


def _candidate(region: np.ndarray, origin: tuple[int, int], s: float, area: int,
               sides: tuple[bool, bool, bool, bool]) -> Candidate | None:  # fmt: skip
    """Normalise one region; ``sides`` = it reaches the image's left, top, right, bottom edge."""
    pad = 2
    filled, holes, filled_px, hole_px, (cx, cy, radius), (wx, wy, wr) = _palm(
        region, pad, PALM_TIE, PALM_OTHER_MIN_SEPARATION, *sides
    )  # fmt: skip
    if filled_px == 0:  # an empty region (a shrunk one can be)
        return None
    return Candidate(
        mask=filled, holes=holes, centre=(cx, cy), radius=max(radius, 1.0),
        origin=(origin[0] - int(round(pad / s)), origin[1] - int(round(pad / s))), scale=s, area=area,
        touches_border=any(sides), mask_px=filled_px, hole_px=hole_px, widest=None if wr < 0 else (wx, wy, wr),
    )  # fmt: skip


@njit(cache=True, nogil=True)
def _palm(region: np.ndarray, pad: int, tie: float, other_separation: float, left: bool, top: bool, right: bool,
          bottom: bool) -> tuple:  # fmt: skip
    """The padded, hole-filled region, its holes and their pixel counts (:func:`image_kernels.filled_crop`),
    its palm (x, y, R) and its widest point (x, y, R) when the palm was moved off it (x = y = R
    = -1 otherwise): in one compiled call.  The palm is the first maximum of the distance
    transform in row order (as cv2.minMaxLoc gives it) or, for a region that reaches the given
    image edges, the point :func:`_farthest_from_contact` finds among those within ``tie`` of it
    (PALM_TIE); the widest point is kept when the two are more than ``other_separation`` (times
    the larger R) apart."""
    filled, holes, filled_px, hole_px = K.filled_crop(region, pad)
    if filled_px == 0:
        return filled, holes, filled_px, hole_px, (0.0, 0.0, 0.0), (-1.0, -1.0, -1.0)
    dist = K.chamfer_distance(filled)
    h, w = dist.shape
    at = 0
    for i in range(1, h * w):
        if dist.flat[i] > dist.flat[at]:
            at = i
    cy, cx = at // w, at % w
    radius = float(dist[cy, cx])
    widest = (-1.0, -1.0, -1.0)
    if left or top or right or bottom:
        fy, fx = _farthest_from_contact(filled, dist, tie * radius, pad, left, top, right, bottom)
        if fy >= 0:
            wy, wx, wr = cy, cx, radius
            cy, cx = fy, fx
            radius = float(dist[cy, cx])
            if math.hypot(cx - wx, cy - wy) > other_separation * max(radius, wr):
                widest = (float(wx), float(wy), wr)
    return filled, holes, filled_px, hole_px, (float(cx), float(cy), radius), widest


def _split_by_colour(region: np.ndarray, crop: np.ndarray, origin: tuple[int, int], s: float, min_area: int,
                     image_size: tuple[int, int]) -> list[tuple]:  # fmt: skip
    """The largest parts of a region after k-means clustering of its colours (YCrCb), as
    (area in image px, part mask, origin, sides it touches, scale)."""
    crop = np.ascontiguousarray(crop)
    if SPLIT_MEDIAN_PX > 1:
        crop = cv2.medianBlur(crop, SPLIT_MEDIAN_PX)
    ycc = cv2.cvtColor(crop, cv2.COLOR_RGB2YCrCb)
    sample, region_area = _colour_sample(ycc, region, SPLIT_LUMA_WEIGHT, SPLIT_SAMPLE)
    if region_area < 20:
        return []
    # k-means++ seeded from a fixed state: deterministic for a given frame (cv2.kmeans after
    # cv2.setRNGSeed(12345), reproduced: kmeans.py)
    centres = kmeans_pp(sample, SPLIT_CLUSTERS, 10, 1.0, 12345)
    if _widest_gap(centres.astype(np.float64)) < SPLIT_MIN_DISTANCE:
        return []
    cluster, counts = _nearest_centre(ycc, region, SPLIT_LUMA_WEIGHT, centres)  # 0 outside, 1.. inside
    # an opening only shrinks: a cluster with too few pixels cannot hold a part large enough
    wanted = counts / (s * s) >= min_area
    labels, stats = _opened_parts(cluster, wanted, s, min_area, SPLIT_MAX_SHARE * region_area)
    parts = [(st[4], lab, st) for lab, st in enumerate(stats.tolist(), start=1)]  # (area, label, box)
    parts.sort(key=lambda p: (-p[0], p[2][1], p[2][0]))  # the largest first; equal ones from the top left
    out = []
    for parea, lab, (px, py, pw, ph, _) in parts[:MAX_SPLIT_PARTS]:
        sub = (labels[py : py + ph, px : px + pw] == lab).astype(np.uint8)
        ox, oy = origin[0] + int(round(px / s)), origin[1] + int(round(py / s))
        sides = (ox <= 0, oy <= 0, ox + pw / s >= image_size[0] - 1, oy + ph / s >= image_size[1] - 1)
        out.append((int(round(parea / (s * s))), sub, (ox, oy), sides, s))
    return out


@njit(cache=True, nogil=True)
def _farthest_from_contact(filled: np.ndarray, dist: np.ndarray, tie: float, pad: int, left: bool, top: bool,
                           right: bool, bottom: bool) -> tuple[int, int]:  # fmt: skip
    """(y, x) of the pixel whose ``dist`` is at least ``tie`` and that lies farthest (Euclidean)
    from where the region touches the image's edges, the rows and columns ``pad`` inside the
    padded crop on the given sides; the first such pixel in row order on a tie; (-1, -1) if the
    region touches no edge there.

    The contact pixels lie on at most four lines, so they are kept as runs on those lines and
    each pixel's distance is the least over the runs: no distance transform of the whole crop.
    """
    h, w = filled.shape
    runs = np.empty((4 * (max(h, w) // 2 + 1), 4), np.int64)  # (axis, line, first, last): axis 0 = a row
    n = 0
    for side in range(4):
        if not (left, top, right, bottom)[side]:
            continue
        on_row = side == 1 or side == 3
        line = pad if side < 2 else (h - pad - 1 if on_row else w - pad - 1)
        length = w if on_row else h
        start = -1
        for i in range(length + 1):
            inside = i < length and (filled[line, i] if on_row else filled[i, line]) != 0
            if inside and start < 0:
                start = i
            elif not inside and start >= 0:
                runs[n, 0], runs[n, 1], runs[n, 2], runs[n, 3] = 0 if on_row else 1, line, start, i - 1
                n += 1
                start = -1
    if n == 0:
        return -1, -1
    best, by, bx = -1.0, -1, -1
    for y in range(h):
        for x in range(w):
            if dist[y, x] < tie:
                continue
            near = np.inf
            for k in range(n):
                along, across = (x, y) if runs[k, 0] == 0 else (y, x)  # position along the line, off it
                gap = max(runs[k, 2] - along, 0, along - runs[k, 3])
                off = across - runs[k, 1]
                near = min(near, float(gap * gap + off * off))
            if near > best:
                best, by, bx = near, y, x
    return by, bx


@njit(cache=True, nogil=True)
def _opened_parts(cluster: np.ndarray, wanted: np.ndarray, s: float, min_area: float,
                  max_px: float) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The parts of a cluster label image (0 = outside the region, k = cluster k): each wanted
    cluster's pixels after an opening by the 3x3 cross, cut into 8-connected components.

    Returns an int32 image of part numbers (1 .., 0 elsewhere) and each part's (x, y, w, h,
    area), for the parts of at least ``min_area`` image pixels (``s`` crop pixels per image
    pixel) and fewer than ``max_px`` crop pixels, numbered cluster by cluster and, within one,
    in the order a row-by-row scan first meets them.  These are the parts OpenCV's
    morphologyEx(MORPH_OPEN) and connectedComponentsWithStats give cluster by cluster (an
    erosion does not erode at the image's edge; tested), without a dozen calls on small images.
    """
    h, w = cluster.shape
    eroded = np.zeros((h, w), np.bool_)
    opened = np.zeros((h, w), np.uint8)
    wanted_values = np.zeros(256, np.bool_)
    wanted_values[: wanted.shape[0]] = wanted
    for y in range(h):
        for x in range(w):
            k = cluster[y, x]
            if k == 0 or not wanted[k]:
                continue
            up = y == 0 or cluster[y - 1, x] == k  # outside the image counts as inside (OpenCV's
            down = y == h - 1 or cluster[y + 1, x] == k  #   default border for an erosion)
            eroded[y, x] = up and down and (x == 0 or cluster[y, x - 1] == k) and (x == w - 1 or cluster[y, x + 1] == k)
    for y in range(h):
        for x in range(w):
            k = cluster[y, x]
            if k != 0 and wanted[k] and (eroded[y, x] or (y > 0 and eroded[y - 1, x] and cluster[y - 1, x] == k)
                                         or (y < h - 1 and eroded[y + 1, x] and cluster[y + 1, x] == k)
                                         or (x > 0 and eroded[y, x - 1] and cluster[y, x - 1] == k)
                                         or (x < w - 1 and eroded[y, x + 1] and cluster[y, x + 1] == k)):  # fmt: skip
                opened[y, x] = k
    run_y, run_x0, run_x1, run_v, root = K.joined_runs(opened, wanted_values, True)
    size, x_lo, x_hi, y_lo, y_hi = K.part_boxes(run_y, run_x0, run_x1, root, h, w)
    runs = run_y.shape[0]
    number = np.zeros(runs, np.int64)  # each kept part's number, at its root run
    stats = np.empty((runs, 5), np.int64)
    n = 0
    for k in range(1, wanted.shape[0]):  # cluster by cluster, each in the order a scan meets them
        if not wanted[k]:
            continue
        for r in range(runs):
            if root[r] == r and run_v[r] == k and size[r] / (s * s) >= min_area and size[r] < max_px:
                stats[n, 0], stats[n, 1] = x_lo[r], y_lo[r]
                stats[n, 2], stats[n, 3], stats[n, 4] = x_hi[r] - x_lo[r] + 1, y_hi[r] - y_lo[r] + 1, size[r]
                n += 1
                number[r] = n
    labels = np.zeros((h, w), np.int32)
    K.paint_parts(run_y, run_x0, run_x1, root, number, labels)
    return labels, stats[:n].copy()


@njit(cache=True, nogil=True)
def _widest_gap(centres: np.ndarray) -> float:
    """Largest distance between two of the rows of ``centres``."""
    best = 0.0
    for i in range(centres.shape[0]):
        for j in range(i + 1, centres.shape[0]):
            d = 0.0
            for c in range(centres.shape[1]):
                d += (centres[i, c] - centres[j, c]) ** 2
            best = max(best, d)
    return np.sqrt(best)


@njit(cache=True, nogil=True)
def _colour_sample(ycc: np.ndarray, region: np.ndarray, luma_weight: float, target: int) -> tuple[np.ndarray, int]:
    """The colours (Y times ``luma_weight``, Cr, Cb; float32) of every n-th pixel of ``region``
    in row order, n = max(1, its pixels // ``target``), from the uint8 YCrCb crop ``ycc``; and
    the region's pixel count."""
    h, w = region.shape
    n = 0
    for y in range(h):
        for x in range(w):
            n += region[y, x] != 0
    step = max(1, n // target)
    out = np.empty(((n + step - 1) // step, 3), np.float32)
    lw = np.float32(luma_weight)
    i = j = 0
    for y in range(h):
        for x in range(w):
            if region[y, x] != 0:
                if i % step == 0:
                    out[j, 0] = np.float32(ycc[y, x, 0]) * lw
                    out[j, 1] = np.float32(ycc[y, x, 1])
                    out[j, 2] = np.float32(ycc[y, x, 2])
                    j += 1
                i += 1
    return out, n


@njit(cache=True, nogil=True)
def _nearest_centre(ycc: np.ndarray, region: np.ndarray, luma_weight: float,
                    centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Label image (uint8): 1 + the index of the centre nearest to each pixel of ``region``
    (its colour as :func:`_colour_sample` takes it; squared distance, the first centre on a
    tie), 0 outside the region; and the count of each label."""
    h, w = region.shape
    out = np.zeros((h, w), np.uint8)
    counts = np.zeros(centres.shape[0] + 1, np.int64)
    lw = np.float32(luma_weight)
    for y in range(h):
        for x in range(w):
            if region[y, x] == 0:
                counts[0] += 1
                continue
            p0, p1, p2 = np.float32(ycc[y, x, 0]) * lw, np.float32(ycc[y, x, 1]), np.float32(ycc[y, x, 2])
            best, arg = np.inf, 0
            for k in range(centres.shape[0]):
                d = 0.0
                d += (p0 - centres[k, 0]) ** 2
                d += (p1 - centres[k, 1]) ** 2
                d += (p2 - centres[k, 2]) ** 2
                if d < best:
                    best, arg = d, k
            out[y, x] = arg + 1
            counts[arg + 1] += 1
    return out, counts


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the colour-split kernels now, not on the first large region."""
    _widest_gap(np.zeros((2, 3)))
    _farthest_from_contact(np.ones((3, 3), np.uint8), np.ones((3, 3), np.float32), 0.5, 0, True, False, False, False)
    _colour_sample(np.zeros((3, 3, 3), np.uint8), np.ones((3, 3), np.uint8), 0.5, 4)
    _nearest_centre(np.zeros((3, 3, 3), np.uint8), np.ones((3, 3), np.uint8), 0.5, np.zeros((2, 3), np.float32))
    kmeans_pp(np.arange(12, dtype=np.float32).reshape(4, 3), 2, 10, 1.0, 1)
    _opened_parts(np.ones((3, 3), np.uint8), np.ones(2, np.bool_), 1.0, 1.0, 10.0)
    K.filled_crop(np.zeros((3, 3), np.uint8), 2)
    _palm(np.ones((3, 3), np.uint8), 2, 0.8, 0.5, True, False, False, False)
    K.largest_components(np.ones((3, 3), np.uint8), 3, 1)
    segment_mask(np.zeros((3, 3, 3), np.float32), np.ones((3, 3), np.uint8), 1.0, 1, False)
