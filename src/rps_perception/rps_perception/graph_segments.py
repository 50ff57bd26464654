"""Cutting a skin mask into objects along colour edges: Felzenszwalb & Huttenlocher's graph
segmentation (IJCV 2004), restricted to the mask's pixels.

A hand held before a skin-coloured wall, a face or a forearm of another tone is one region of
the skin mask, but its outline is a colour edge.  The graph joins each mask pixel to its mask
neighbours (4- or 8-connected), weighted by their colour difference (Euclidean, in the image's
channels, as the caller gives it: blurred or not); edges are taken in increasing weight, and two segments
merge when the edge between them is no heavier than either's internal difference plus
``k / size``.  Segments smaller than ``min_size`` are then merged into a neighbour.

One compiled pass over a 160 x 120 frame's mask: the edge weights are sorted by counting (they
are bounded by the colour range), and segments are joined by union-find.  OpenCV's own version
(``cv2.ximgproc``, in opencv-contrib) segments the whole frame, not a mask, and takes 14-19 ms
on such a frame.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rps_perception.image_kernels import find_root as _find

WEIGHT_BINS_PER_UNIT = 8  # the counting sort orders edges by weight to 1/8 of a colour unit (edges
#   closer than that keep their scan order); the merge test uses the exact weight
MAX_BIN = int(442 * WEIGHT_BINS_PER_UNIT)  # weights of 8-bit colours are under 442 (255 * sqrt 3);
#   heavier ones (an image outside 0..255) share the last bin


@njit(cache=True, nogil=True)
def _join(parent: np.ndarray, size: np.ndarray, a: int, b: int) -> int:
    """Join the sets of roots ``a`` and ``b`` (the smaller under the larger); the new root.  Which
    of two equal sets becomes the root does not change any later merge: those read sizes only."""
    if size[a] < size[b]:
        a, b = b, a
    parent[b] = a
    size[a] += size[b]
    return a


@njit(cache=True, nogil=True, inline="always")
def _edge(node: np.ndarray, img: np.ndarray, p0: float, p1: float, p2: float, a: int, yy: int, xx: int,
          ea: np.ndarray, eb: np.ndarray, ew: np.ndarray, eg: np.ndarray, count: np.ndarray,
          m: int) -> int:  # fmt: skip
    """Edge number ``m`` from node ``a`` (of colour p0, p1, p2) to the pixel (yy, xx) if that is a
    mask pixel: its ends, weight and weight bin, counted in its bin; the next edge's number."""
    b = node[yy, xx]
    if b < 0:
        return m
    d0, d1, d2 = p0 - img[yy, xx, 0], p1 - img[yy, xx, 1], p2 - img[yy, xx, 2]
    weight = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    g = min(int(weight * WEIGHT_BINS_PER_UNIT), MAX_BIN)
    ea[m], eb[m], ew[m], eg[m] = a, b, weight, g
    count[g + 1] += 1
    return m + 1


@njit(cache=True, nogil=True)
def segment_mask(img: np.ndarray, mask: np.ndarray, k: float, min_size: int,
                 eight: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segments of the non-zero pixels of ``mask`` (h, w) in the float32 image ``img`` (h, w, 3),
    its pixels joined to their 8 neighbours (``eight``) or 4.

    Returns an int32 image of segment numbers (1 .. n, numbered in the order a row-by-row scan
    first meets them; 0 outside the mask), each segment's (x, y, w, h, area) and the flat index
    (y * w + x) of the first of its pixels that scan meets.  Mask pixels
    are joined only through mask pixels, so no segment leaves a connected region of the mask.
    """
    h, w = mask.shape
    node = np.full((h, w), -1, np.int32)
    n = 0
    for y in range(h):
        for x in range(w):
            if mask[y, x] != 0:
                node[y, x] = n
                n += 1
    labels = np.zeros((h, w), np.int32)
    if n == 0:
        return labels, np.zeros((0, 5), np.int64), np.zeros(0, np.int64)
    # edges to the right, down-left, down and down-right neighbours inside the mask (the first and
    # the third only when not ``eight``), counted by weight bin as they are made
    ea = np.empty(4 * n, np.int32)
    eb = np.empty(4 * n, np.int32)
    ew = np.empty(4 * n, np.float32)
    eg = np.empty(4 * n, np.int32)
    count = np.zeros(MAX_BIN + 2, np.int64)
    m = 0
    for y in range(h):
        down = y + 1 < h
        for x in range(w):
            a = node[y, x]
            if a < 0:
                continue
            p0, p1, p2 = img[y, x, 0], img[y, x, 1], img[y, x, 2]
            if x + 1 < w:
                m = _edge(node, img, p0, p1, p2, a, y, x + 1, ea, eb, ew, eg, count, m)
            if down:
                if eight and x > 0:
                    m = _edge(node, img, p0, p1, p2, a, y + 1, x - 1, ea, eb, ew, eg, count, m)
                m = _edge(node, img, p0, p1, p2, a, y + 1, x, ea, eb, ew, eg, count, m)
                if eight and x + 1 < w:
                    m = _edge(node, img, p0, p1, p2, a, y + 1, x + 1, ea, eb, ew, eg, count, m)
    # counting sort of the edges by their weight bin, into contiguous sorted arrays (the merge
    # pass then reads them in order, and only the union-find's arrays at random)
    for g in range(1, MAX_BIN + 2):
        count[g] += count[g - 1]
    sa = np.empty(m, np.int32)
    sb = np.empty(m, np.int32)
    sw = np.empty(m, np.float32)
    for e in range(m):
        i = count[eg[e]]
        sa[i], sb[i], sw[i] = ea[e], eb[e], ew[e]
        count[eg[e]] += 1
    parent = np.arange(n).astype(np.int32)
    size = np.ones(n, np.int32)
    threshold = np.full(n, np.float32(k), np.float32)
    kf = np.float32(k)
    for i in range(m):
        a, b = _find(parent, sa[i]), _find(parent, sb[i])
        if a != b and sw[i] <= threshold[a] and sw[i] <= threshold[b]:
            r = _join(parent, size, a, b)
            threshold[r] = sw[i] + kf / size[r]
    # each pixel's segment (numbered in scan order), then small segments merged into the neighbour
    # they differ least from, on the segments' own (small) union-find
    seg = np.empty(n, np.int32)
    number = np.full(n, -1, np.int32)
    s = 0
    for a in range(n):
        r = _find(parent, a)
        if number[r] < 0:
            number[r] = s
            s += 1
        seg[a] = number[r]
    seg_parent = np.arange(s).astype(np.int32)
    seg_size = np.zeros(s, np.int32)
    for a in range(n):
        seg_size[seg[a]] += 1
    for i in range(m if min_size > 1 else 0):
        if seg[sa[i]] == seg[sb[i]]:  # most edges lie within a segment: no look-up needed
            continue
        a, b = _find(seg_parent, seg[sa[i]]), _find(seg_parent, seg[sb[i]])
        if a != b and (seg_size[a] < min_size or seg_size[b] < min_size):
            _join(seg_parent, seg_size, a, b)
    final = np.full(s, -1, np.int64)
    stats = np.empty((s, 5), np.int64)
    first = np.empty(s, np.int64)
    s2 = 0
    for y in range(h):
        for x in range(w):
            a = node[y, x]
            if a < 0:
                continue
            r = _find(seg_parent, seg[a])
            if final[r] < 0:
                final[r] = s2
                first[s2] = y * w + x
                stats[s2, 0], stats[s2, 1], stats[s2, 2], stats[s2, 3], stats[s2, 4] = x, y, x, y, 0
                s2 += 1
            j = final[r]
            labels[y, x] = j + 1
            stats[j, 0] = min(stats[j, 0], x)
            stats[j, 2] = max(stats[j, 2], x)
            stats[j, 3] = max(stats[j, 3], y)
            stats[j, 4] += 1
    s = s2
    out = stats[:s].copy()
    for j in range(s):  # (x0, y0, x1, y1) -> (x, y, w, h)
        out[j, 2] = out[j, 2] - out[j, 0] + 1
        out[j, 3] = out[j, 3] - out[j, 1] + 1
    return labels, out, first[:s].copy()
