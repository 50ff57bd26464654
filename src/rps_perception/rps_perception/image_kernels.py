"""Small image operations of OpenCV, reproduced in numba for the classifier's small images.

On a 160 x 120 frame and crops of a few thousand pixels, an OpenCV call costs more in dispatch,
set-up and cold caches than in work.  These give OpenCV's results (to the bit, but for
``chamfer_distance``: tested against OpenCV in tests/perception/test_image_kernels.py) in one compiled
pass each, and are called from other compiled kernels without a Python round trip:

- ``joined_runs`` / ``part_boxes`` / ``paint_parts`` / ``largest_components``: 8-connected parts
  from row runs joined by union-find (cv2.connectedComponentsWithStats, in the order OpenCV's
  Grana labelling numbers them);
- ``filled_crop``: a region padded, its holes filled (cv2.copyMakeBorder + cv2.floodFill);
- ``count_parts``: how many 8-connected parts (cv2.connectedComponents);
- ``chamfer_distance``: cv2.distanceTransform(DIST_L2, 3), to 1 ulp;
- ``warp_linear``: cv2.warpAffine, bilinear, with the edge replicated.
"""

from __future__ import annotations

import numpy as np
from numba import njit

ANY_VALUE = np.ones(256, np.bool_)  # joined_runs: every non-zero value counts


@njit(cache=True, nogil=True)
def joined_runs(img: np.ndarray, wanted: np.ndarray, by_value: bool) -> tuple:
    """The runs of non-zero values ``v`` with ``wanted[v]`` along the rows of the uint8 ``img``
    (row, first and last column, value; in row order), and for each the index of the first run of
    its 8-connected part (runs joined by union-find, the smaller index the root).  With
    ``by_value``, a run and a part hold one value (a run ends where the value changes); without,
    all non-zero values are one (and a run's value is 1).  The first run of a part holds the
    first of its pixels a row-by-row scan meets."""
    h, w = img.shape
    cap = h * w + 1 if by_value else h * ((w + 1) // 2) + 1  # runs a row can hold at most
    run_y = np.empty(cap, np.int64)
    run_x0 = np.empty(cap, np.int64)
    run_x1 = np.empty(cap, np.int64)
    run_v = np.empty(cap, np.int64)
    root = np.empty(cap, np.int64)
    n = 0
    prev_lo = prev_hi = 0  # the previous row's runs: [prev_lo, prev_hi)
    for y in range(h):
        row_lo = n
        x = 0
        while x < w:
            v = img[y, x]
            if v == 0 or not wanted[v]:
                x += 1
                continue
            x0 = x
            if by_value:
                while x < w and img[y, x] == v:
                    x += 1
            else:
                v = 1
                while x < w and img[y, x] != 0:
                    x += 1
            run_y[n], run_x0[n], run_x1[n], run_v[n], root[n] = y, x0, x - 1, v, n
            for q in range(prev_lo, prev_hi):  # 8-connected: the previous row's runs from x0 - 1 to x
                if run_x0[q] > x:
                    break
                if run_x1[q] >= x0 - 1 and run_v[q] == v:
                    a, b = n, q
                    while root[a] != a:
                        root[a] = root[root[a]]
                        a = root[a]
                    while root[b] != b:
                        root[b] = root[root[b]]
                        b = root[b]
                    if a < b:
                        root[b] = a
                    elif b < a:
                        root[a] = b
            n += 1
        prev_lo, prev_hi = row_lo, n
    for r in range(n):  # every run straight to its root (roots come before their runs)
        root[r] = root[root[r]]
    return run_y[:n], run_x0[:n], run_x1[:n], run_v[:n], root[:n]


@njit(cache=True, nogil=True)
def part_boxes(run_y: np.ndarray, run_x0: np.ndarray, run_x1: np.ndarray, root: np.ndarray, h: int,
               w: int) -> tuple:  # fmt: skip
    """For the parts of :func:`joined_runs`' runs (in an h x w image), at each part's root run:
    its pixel count and its first and last column and row (area, x_lo, x_hi, y_lo, y_hi)."""
    n = run_y.shape[0]
    area = np.zeros(n, np.int64)
    x_lo = np.full(n, w, np.int64)
    x_hi = np.full(n, -1, np.int64)
    y_lo = np.full(n, h, np.int64)
    y_hi = np.full(n, -1, np.int64)
    for r in range(n):
        c = root[r]
        area[c] += run_x1[r] - run_x0[r] + 1
        x_lo[c] = min(x_lo[c], run_x0[r])
        x_hi[c] = max(x_hi[c], run_x1[r])
        y_lo[c] = min(y_lo[c], run_y[r])
        y_hi[c] = max(y_hi[c], run_y[r])
    return area, x_lo, x_hi, y_lo, y_hi


@njit(cache=True, nogil=True)
def paint_parts(run_y: np.ndarray, run_x0: np.ndarray, run_x1: np.ndarray, root: np.ndarray, number: np.ndarray,
                out: np.ndarray) -> None:  # fmt: skip
    """Write ``number[root]`` into ``out`` at the pixels of every run whose part (root run) has a
    number above 0."""
    for r in range(run_y.shape[0]):
        v = number[root[r]]
        if v > 0:
            for x in range(run_x0[r], run_x1[r] + 1):
                out[run_y[r], x] = v


@njit(cache=True, nogil=True)
def largest_components(mask: np.ndarray, max_regions: int, min_area: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``max_regions`` largest 8-connected parts of the non-zero pixels of ``mask`` that have
    at least ``min_area`` pixels: an image of their numbers (1 = the largest, 0 elsewhere) and
    their (x, y, w, h, area), largest first.  Parts of equal area keep the order OpenCV's block-
    based labelling (Grana's, cv2.CCL_GRANA) numbers them in: that of the first 2x2 block, in
    row order of blocks, that holds a pixel of theirs.  The same regions as
    cv2.connectedComponentsWithStats and a stable sort by area (tested), from runs of pixels
    joined by union-find, without a label per pixel or statistics for every speck."""
    h, w = mask.shape
    run_y, run_x0, run_x1, _, root = joined_runs(mask, ANY_VALUE, False)
    n = run_y.shape[0]
    area, x_lo, x_hi, y_lo, y_hi = part_boxes(run_y, run_x0, run_x1, root, h, w)
    first_block = np.full(n, h * w, np.int64)
    bw_blocks = (w + 1) // 2
    for r in range(n):
        c = root[r]
        first_block[c] = min(first_block[c], (run_y[r] // 2) * bw_blocks + run_x0[r] // 2)
    number = np.zeros(n, np.int64)  # 1 + each chosen part's rank, at its root run
    stats = np.empty((max_regions, 5), np.int64)
    k = 0
    while k < max_regions:  # the largest left (the first block first on a tie), if large enough
        best = -1
        for r in range(n):
            if root[r] != r or area[r] < min_area or number[r] > 0:
                continue
            if best < 0 or area[r] > area[best] or (area[r] == area[best] and first_block[r] < first_block[best]):
                best = r
        if best < 0:
            break
        number[best] = k + 1
        stats[k, 0], stats[k, 1] = x_lo[best], y_lo[best]
        stats[k, 2], stats[k, 3], stats[k, 4] = x_hi[best] - x_lo[best] + 1, y_hi[best] - y_lo[best] + 1, area[best]
        k += 1
    picked = np.zeros((h, w), np.uint8)
    paint_parts(run_y, run_x0, run_x1, root, number, picked)
    return picked, stats[:k].copy()


DT_HV = np.float32(0.955)  # OpenCV's 3x3 L2 chamfer steps (distanceTransform, DIST_L2, mask 3)
DT_DIAG = np.float32(1.3693)
DT_FAR = np.float32(3.4028234663852886e38)  # FLT_MAX: the distance beyond the crop's edge


@njit(cache=True, nogil=True)
def chamfer_distance(filled: np.ndarray) -> np.ndarray:
    """cv2.distanceTransform(filled, DIST_L2, 3) without its call: the two float32 chamfer passes
    with OpenCV's steps.  Equal to OpenCV 4.13's at every pixel but a few, where paths of the same
    steps in another order meet and OpenCV keeps a sum 1 ulp larger (on 2889 rendered candidates
    33 got another palm radius or centre; frame accuracy on four sets of 2000 was unchanged).

    Each pass takes a row in two sweeps: first the steps from the row before (no pixel of the
    row depends on another's, so the sweep is vectorised), then the step along the row, in
    order.  The minimum of the same sums in another order is the same float: the distances are
    those of the one-sweep passes to the bit (tested), in half the time."""
    h, w = filled.shape
    t = np.empty((h + 2, w + 2), np.float32)
    t[0, :] = DT_FAR
    t[h + 1, :] = DT_FAR
    for y in range(h):
        up = t[y]
        row = t[y + 1]
        row[0] = DT_FAR
        row[w + 1] = DT_FAR
        f = filled[y]
        for x in range(w):  # the row above's three steps: no dependence, vectorised
            d = up[x] + DT_DIAG
            u = up[x + 1] + DT_HV
            d = u if d > u else d
            u = up[x + 2] + DT_DIAG
            d = u if d > u else d
            row[x + 1] = d if f[x] != 0 else np.float32(0.0)
        left = row[0]
        for x in range(w):  # then the step from the left, in order
            d = row[x + 1]
            u = left + DT_HV
            d = u if d > u else d
            d = d if f[x] != 0 else np.float32(0.0)
            row[x + 1] = d
            left = d
    out = np.empty((h, w), np.float32)
    for y in range(h - 1, -1, -1):
        row = t[y + 1]
        down = t[y + 2]
        for x in range(w):
            d = row[x + 1]
            u = down[x + 2] + DT_DIAG
            d = u if d > u else d
            u = down[x + 1] + DT_HV
            d = u if d > u else d
            u = down[x] + DT_DIAG
            d = u if d > u else d
            row[x + 1] = d
        right = row[w + 1]
        for x in range(w - 1, -1, -1):
            d = row[x + 1]
            u = right + DT_HV
            d = u if d > u else d
            row[x + 1] = d
            out[y, x] = d
            right = d
    return out


@njit(cache=True, nogil=True)
def find_root(parent: np.ndarray, a: int) -> int:
    """The root of ``a`` in a union-find forest (path halving)."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True, nogil=True)
def filled_crop(region: np.ndarray, pad: int) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The region (non-zero pixels) padded by ``pad`` >= 1 zero pixels on every side with its
    interior holes filled, uint8 0/1; its holes alone; and the pixel counts of both.  A pixel is
    outside when it is 4-connected to the padded corner through zero pixels (cv2.copyMakeBorder
    and cv2.floodFill's fill from (0, 0), without their call costs); every other pixel is the
    filled region, and those of them that are zero in ``region`` are its holes.

    The zero pixels are taken as row runs, each joined to the runs of the row before that share a
    column with it (union-find, the smaller number the root); outside is the component of the top
    pad row.  The same pixels as a flood fill from the corner (tested), in 0.6 of its time."""
    if pad < 1:
        raise ValueError("filled_crop needs pad >= 1")
    h, w = region.shape
    hp, wp = h + 2 * pad, w + 2 * pad
    cap = hp * (wp // 2 + 1)
    x0s = np.empty(cap, np.int32)
    x1s = np.empty(cap, np.int32)
    ys = np.empty(cap, np.int32)
    parent = np.empty(cap, np.int32)
    n = 0
    prev_lo = prev_hi = 0
    for y in range(hp):
        lo = n
        ry = y - pad
        if ry < 0 or ry >= h:
            x0s[n], x1s[n], ys[n], parent[n] = 0, wp - 1, y, n
            n += 1
        else:
            row = region[ry]
            start = 0  # the left pad is zero: a run starts at 0
            x = 0
            while x < w:
                if row[x] != 0:
                    if start >= 0:
                        x0s[n], x1s[n], ys[n], parent[n] = start, x + pad - 1, y, n
                        n += 1
                        start = -1
                elif start < 0:
                    start = x + pad
                x += 1
            if start < 0:
                start = w + pad
            x0s[n], x1s[n], ys[n], parent[n] = start, wp - 1, y, n  # through the right pad
            n += 1
        i, j = prev_lo, lo  # join this row's runs to the previous row's they share a column with
        while i < prev_hi and j < n:
            if x0s[i] <= x1s[j] and x0s[j] <= x1s[i]:
                a, b = find_root(parent, i), find_root(parent, j)
                if a != b:
                    if a < b:
                        parent[b] = a
                    else:
                        parent[a] = b
            if x1s[i] < x1s[j]:
                i += 1
            else:
                j += 1
        prev_lo, prev_hi = lo, n
    out = np.ones((hp, wp), np.uint8)
    outside = 0
    for k in range(n):
        if find_root(parent, k) == 0:  # the component of the top pad row: everything outside
            outside += x1s[k] - x0s[k] + 1
            out[ys[k], x0s[k] : x1s[k] + 1] = 0
    holes = np.zeros((hp, wp), np.uint8)
    filled_px = hp * wp - outside
    hole_px = 0
    for ry in range(h):  # a hole: a zero of the region not outside (the pads are all outside)
        row, o, hl = region[ry], out[ry + pad], holes[ry + pad]
        for rx in range(w):
            if row[rx] == 0 and o[rx + pad] != 0:
                hl[rx + pad] = 1
                hole_px += 1
    return out, holes, filled_px, hole_px


@njit(cache=True, nogil=True)
def count_parts(img: np.ndarray) -> int:
    """The number of 8-connected parts of the non-zero pixels of ``img`` (what
    cv2.connectedComponents(img, connectivity=8) counts, less the background)."""
    h, w = img.shape
    seen = np.zeros((h, w), np.bool_)
    stack = np.empty((h * w, 2), np.int64)
    n = 0
    for y0 in range(h):
        for x0 in range(w):
            if img[y0, x0] == 0 or seen[y0, x0]:
                continue
            n += 1
            seen[y0, x0] = True
            stack[0, 0], stack[0, 1] = y0, x0
            top = 1
            while top > 0:
                top -= 1
                y, x = stack[top, 0], stack[top, 1]
                for dy in range(-1, 2):
                    for dx in range(-1, 2):
                        yy, xx = y + dy, x + dx
                        if 0 <= yy < h and 0 <= xx < w and img[yy, xx] != 0 and not seen[yy, xx]:
                            seen[yy, xx] = True
                            stack[top, 0], stack[top, 1] = yy, xx
                            top += 1
    return n


@njit(cache=True, nogil=True)
def warp_linear(src: np.ndarray, m: np.ndarray, size: int) -> np.ndarray:
    """cv2.warpAffine(src, m, (size, size), flags=INTER_LINEAR, borderMode=BORDER_REPLICATE) of a
    uint8 image (INTER_AREA, which the warp does not have, is taken as INTER_LINEAR), to the bit,
    without its call (15 against 25-37 us for 64 x 64): the map inverted as OpenCV inverts it, each patch
    pixel's source position in OpenCV's fixed point (1/1024 px rounded to 1/32, the rounding
    offsets its own), and its 2x2 neighbours weighted in 1/32768 and rounded (tested on random
    maps)."""
    m0, m1, m2, m3, m4, m5 = m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2]
    det = m0 * m4 - m1 * m3
    det = 1.0 / det if det != 0 else 0.0
    a11, a22 = m4 * det, m0 * det
    m0, m1, m3, m4 = a11, m1 * -det, m3 * -det, a22
    m2, m5 = -m0 * m2 - m1 * m5, -m3 * m2 - m4 * m5
    h, w = src.shape
    out = np.empty((size, size), np.uint8)
    adelta = np.empty(size, np.int64)
    bdelta = np.empty(size, np.int64)
    for x in range(size):
        adelta[x] = np.int64(np.rint(m0 * x * 1024))
        bdelta[x] = np.int64(np.rint(m3 * x * 1024))
    for y in range(size):
        x0 = np.int64(np.rint((m1 * y + m2) * 1024)) + 16
        y0 = np.int64(np.rint((m4 * y + m5) * 1024)) + 16
        for x in range(size):
            fx = (x0 + adelta[x]) >> 5  # in 1/32 px
            fy = (y0 + bdelta[x]) >> 5
            sx, sy = fx >> 5, fy >> 5
            tx, ty = np.int32(fx & 31), np.int32(fy & 31)
            w00, w01 = (32 - ty) * (32 - tx) * 32, (32 - ty) * tx * 32
            w10, w11 = ty * (32 - tx) * 32, ty * tx * 32
            if 0 <= sx < w - 1 and 0 <= sy < h - 1:
                v = (np.int32(src[sy, sx]) * w00 + np.int32(src[sy, sx + 1]) * w01
                     + np.int32(src[sy + 1, sx]) * w10 + np.int32(src[sy + 1, sx + 1]) * w11)  # fmt: skip
            else:
                xa, xb = min(max(sx, 0), w - 1), min(max(sx + 1, 0), w - 1)
                ya, yb = min(max(sy, 0), h - 1), min(max(sy + 1, 0), h - 1)
                v = (np.int32(src[ya, xa]) * w00 + np.int32(src[ya, xb]) * w01
                     + np.int32(src[yb, xa]) * w10 + np.int32(src[yb, xb]) * w11)  # fmt: skip
            out[y, x] = min(max((v + 16384) >> 15, 0), 255)
    return out
