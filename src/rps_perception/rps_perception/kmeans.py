"""OpenCV's k-means with k-means++ seeding (``cv2.kmeans``, ``KMEANS_PP_CENTERS``, one attempt),
compiled by numba: the same centres, bit for bit, without its call cost.

The colour split (``hand_finder``) clusters a few hundred pixels per large skin region, one or
two regions a frame.  ``cv2.kmeans`` spends most of its 50-110 us on those in set-up and
dispatch; this takes 17-27 us for the same work.  It follows OpenCV 4.x's ``modules/core/src/
kmeans.cpp`` step by step, and ``cv::RNG``'s multiply-with-carry generator for the draws, so that
the split's parts, and the model trained on them, stay what they were (tested against
``cv2.kmeans`` on the split's own samples and on random and duplicate-heavy data).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_RNG_MULTIPLIER = np.uint64(4164903690)  # cv::RNG (CV_RNG_COEFF)
_LOW32 = np.uint64(0xFFFFFFFF)
PP_TRIALS = 3  # OpenCV's SPP_TRIALS: candidates drawn for each centre after the first


@njit(cache=True, nogil=True, inline="always")
def _rng_next(state: np.uint64) -> tuple[np.uint64, np.uint32]:
    """cv::RNG::next(): the new state and the 32 bits it yields."""
    state = (state & _LOW32) * _RNG_MULTIPLIER + (state >> np.uint64(32))
    return state, np.uint32(state & _LOW32)


@njit(cache=True, nogil=True, inline="always")
def _sq_dist(a: np.ndarray, i: int, b: np.ndarray, j: int) -> np.float32:
    """Squared distance of rows ``a[i]`` and ``b[j]``, summed in float32 as OpenCV's normL2Sqr does."""
    d = np.float32(0.0)
    for c in range(a.shape[1]):
        t = a[i, c] - b[j, c]
        d += t * t
    return d


@njit(cache=True, nogil=True)
def _pp_centres(data: np.ndarray, k_n: int, state: np.uint64) -> tuple[np.ndarray, np.uint64]:
    """k-means++ seeding (Arthur and Vassilvitskii 2007) as OpenCV's generateCentersPP does it:
    the indices of the ``k_n`` seed rows, and the generator's state after."""
    n = data.shape[0]
    chosen = np.empty(k_n, np.int64)
    dist = np.empty(n, np.float32)  # each row's squared distance to its nearest seed so far
    best_dist = np.empty(n, np.float32)
    trial = np.empty(n, np.float32)
    state, u = _rng_next(state)
    chosen[0] = np.int64(u % np.uint32(n))
    total = 0.0
    for i in range(n):
        dist[i] = _sq_dist(data, i, data, chosen[0])
        total += dist[i]
    for k in range(1, k_n):
        best_total, best = np.inf, -1
        for _ in range(PP_TRIALS):
            state, hi = _rng_next(state)  # cv::RNG's double takes 64 bits from two draws
            state, lo = _rng_next(state)
            p = np.float64((np.uint64(hi) << np.uint64(32)) | np.uint64(lo)) * 5.4210108624275221700372640043497e-20
            p *= total
            ci = 0
            while ci < n - 1:
                p -= dist[ci]
                if p <= 0:
                    break
                ci += 1
            for i in range(n):
                trial[i] = min(_sq_dist(data, i, data, ci), dist[i])
            s = 0.0
            i = 0
            while i + 7 < n:  # OpenCV's unrolled sum: eight float32 added as such, then to the double
                s += trial[i] + trial[i + 1] + trial[i + 2] + trial[i + 3] + trial[i + 4] + trial[i + 5] \
                    + trial[i + 6] + trial[i + 7]  # fmt: skip
                i += 8
            while i < n:
                s += trial[i]
                i += 1
            if s < best_total:
                best_total, best = s, ci
                best_dist, trial = trial, best_dist
        chosen[k] = best
        total = best_total
        dist, best_dist = best_dist, dist
    return chosen, state


@njit(cache=True, nogil=True)
def kmeans_pp(data: np.ndarray, k_n: int, max_iter: int, eps: float, seed: int) -> np.ndarray:
    """The ``k_n`` centres (float32) that ``cv2.setRNGSeed(seed)`` and then ``cv2.kmeans(data, k_n,
    None, (EPS + MAX_ITER, max_iter, eps), 1, KMEANS_PP_CENTERS)`` give, for ``data`` (n, d)
    float32 with n >= k_n.  Lloyd's iterations stop after ``max(max_iter, 2)`` passes or once no
    centre moves by more than ``eps``; an empty cluster takes the farthest row of the largest."""
    n, dims = data.shape
    if k_n < 1 or n < k_n:
        raise ValueError("kmeans_pp: needs at least k_n >= 1 rows")  # as cv2.kmeans refuses it
    state = np.uint64(seed) if seed != 0 else _LOW32  # cv::RNG(0) starts from 0xffffffff
    chosen, state = _pp_centres(data, k_n, state)
    centres = np.empty((k_n, dims), np.float32)
    for k in range(k_n):
        for c in range(dims):
            centres[k, c] = data[chosen[k], c]
    eps2 = max(eps, 0.0) ** 2
    max_iter = min(max(max_iter, 2), 100)
    labels = np.empty(n, np.int64)
    counts = np.zeros(k_n, np.int64)
    old = np.empty((k_n, dims), np.float32)
    base = np.empty((1, dims), np.float32)
    it = 0
    while True:
        shift = np.inf if it == 0 else 0.0
        if it > 0:  # the means of the clusters the last pass assigned
            old[:] = centres
            centres[:] = 0
            counts[:] = 0
            for i in range(n):
                k = labels[i]
                for c in range(dims):
                    centres[k, c] += data[i, c]
                counts[k] += 1
            for k in range(k_n):
                if counts[k] != 0:
                    continue
                largest = 0
                for k1 in range(1, k_n):
                    if counts[largest] < counts[k1]:
                        largest = k1
                scale = np.float32(1.0) / np.float32(counts[largest])
                for c in range(dims):
                    base[0, c] = centres[largest, c] * scale
                far_d, far = 0.0, -1
                for i in range(n):
                    if labels[i] == largest:
                        d = np.float64(_sq_dist(data, i, base, 0))
                        if far_d <= d:
                            far_d, far = d, i
                counts[largest] -= 1
                counts[k] += 1
                labels[far] = k
                for c in range(dims):
                    centres[largest, c] -= data[far, c]
                    centres[k, c] += data[far, c]
            for k in range(k_n):
                scale = np.float32(1.0) / np.float32(counts[k])
                moved = 0.0
                for c in range(dims):
                    centres[k, c] *= scale
                    t = np.float64(centres[k, c] - old[k, c])
                    moved += t * t
                shift = max(shift, moved)
        it += 1
        if it == max_iter or shift <= eps2:
            return centres
        for i in range(n):  # each row to its nearest centre (the first on a tie)
            best, arg = np.inf, 0
            for k in range(k_n):
                d = np.float64(_sq_dist(data, i, centres, k))
                if best > d:
                    best, arg = d, k
            labels[i] = arg
