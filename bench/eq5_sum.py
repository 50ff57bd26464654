"""The sum of Eq. 5 (u_i = sum_j w_ji v_j kappa_j) alone, as the kernel does it and as it might.

The sum is the largest part of a step (docs/calibration.md, "Speed"). This times it on the
weights of a real run (``run_session`` seed 0 for ``--minutes``, its inputs replayed as
``bench/learner_speed.py`` replays them), repeated on the same v, so the synapse arrays sit in
the cache as they do in a step. Each row says whether it gives the kernel's bits:

1. the kernel's sum (``rchp._row_dot``: unsigned indices, 4 partial sums in a fixed order);
2. the same loop with signed int64 positions (numba then wraps negative indices at each access);
3. the zero weights skipped, each term still in its partial sum (per-row lists of the live
   positions of each of the 4 partial sums: same bits);
4. four 16-bit presynaptic indices packed in one 64-bit load (same bits);
5. the zero weights skipped in a new order (a compacted copy: other bits).

Usage: ``.venv/bin/python bench/eq5_sum.py [--minutes 60] [--repeat 3000]``
"""

from __future__ import annotations

import argparse
import time

import learner_speed
import numpy as np
from numba import njit

from rps_learner import network, rchp

U1, U2, U3, U4 = rchp.U1, rchp.U2, rchp.U3, rchp.U4
M16, S16, S32, S48 = np.uint64(0xFFFF), np.uint64(16), np.uint64(32), np.uint64(48)


def network_after(minutes: float) -> network.RCHPNetwork:
    """The network of ``run_session(0, minutes)`` at its end: that run's inputs replayed into it."""
    net = network.RCHPNetwork(learner_speed.P, seed=0)
    learner_speed.replay(net, learner_speed.record_protocol(minutes * 60.0))
    return net


@njit(nogil=True)
def kernel_sum(reps, w, pre, plastic_ptr, fixed_ptr, vk, u):
    for _ in range(reps):
        for i in range(u.shape[0]):
            u[i] = (rchp._row_dot(w, pre, vk, plastic_ptr[i], plastic_ptr[i + 1])
                    + rchp._row_dot(w, pre, vk, fixed_ptr[i], fixed_ptr[i + 1]))  # fmt: skip


@njit(nogil=True)
def _signed_row(w, pre, vk, start, stop):
    s0 = s1 = s2 = s3 = 0.0
    q = start
    while q + 4 <= stop:
        s0 += w[q] * vk[pre[q]]
        s1 += w[q + 1] * vk[pre[q + 1]]
        s2 += w[q + 2] * vk[pre[q + 2]]
        s3 += w[q + 3] * vk[pre[q + 3]]
        q += 4
    while q < stop:
        s0 += w[q] * vk[pre[q]]
        q += 1
    return (s0 + s1) + (s2 + s3)


@njit(nogil=True)
def signed_sum(reps, w, pre, plastic_ptr, fixed_ptr, vk, u):
    for _ in range(reps):
        for i in range(u.shape[0]):
            u[i] = (_signed_row(w, pre, vk, plastic_ptr[i], plastic_ptr[i + 1])
                    + _signed_row(w, pre, vk, fixed_ptr[i], fixed_ptr[i + 1]))  # fmt: skip


@njit(nogil=True)
def build_lanes(w, plastic_ptr, lanes, lane_start, lane_count):
    """Per row and partial sum, the positions of the nonzero plastic weights, ascending."""
    for i in range(plastic_ptr.shape[0] - 1):
        lo = plastic_ptr[i]
        length = plastic_ptr[i + 1] - lo
        chunks = length // U4
        first = length - U3 * chunks  # partial sum 0 also takes the remainder
        lane_start[i, 0] = lo
        lane_start[i, 1] = lo + first
        lane_start[i, 2] = lo + first + chunks
        lane_start[i, 3] = lo + first + U2 * chunks
        lane_count[i, :] = 0
        for k in range(length):
            q = lo + np.uint64(k)
            if w[q] != 0.0:
                lane = k % 4 if k < 4 * chunks else 0
                lanes[lane_start[i, lane] + lane_count[i, lane]] = q
                lane_count[i, lane] += 1


@njit(nogil=True)
def lane_sum(reps, w, pre, fixed_ptr, vk, u, lanes, lane_start, lane_count):
    for _ in range(reps):
        for i in range(u.shape[0]):
            a0, a1, a2, a3 = lane_start[i, 0], lane_start[i, 1], lane_start[i, 2], lane_start[i, 3]
            c0, c1, c2, c3 = lane_count[i, 0], lane_count[i, 1], lane_count[i, 2], lane_count[i, 3]
            both = min(min(c0, c1), min(c2, c3))
            s0 = s1 = s2 = s3 = 0.0
            for k in range(both):
                q = lanes[a0 + k]
                s0 += w[q] * vk[pre[q]]
                q = lanes[a1 + k]
                s1 += w[q] * vk[pre[q]]
                q = lanes[a2 + k]
                s2 += w[q] * vk[pre[q]]
                q = lanes[a3 + k]
                s3 += w[q] * vk[pre[q]]
            for k in range(both, c0):
                s0 += w[lanes[a0 + k]] * vk[pre[lanes[a0 + k]]]
            for k in range(both, c1):
                s1 += w[lanes[a1 + k]] * vk[pre[lanes[a1 + k]]]
            for k in range(both, c2):
                s2 += w[lanes[a2 + k]] * vk[pre[lanes[a2 + k]]]
            for k in range(both, c3):
                s3 += w[lanes[a3 + k]] * vk[pre[lanes[a3 + k]]]
            u[i] = ((s0 + s1) + (s2 + s3)) + rchp._row_dot(w, pre, vk, fixed_ptr[i], fixed_ptr[i + 1])


def pack_indices(pre, ptrs):
    """Four 16-bit presynaptic indices per 64-bit word, for each row's whole groups of four."""
    words, firsts = [], []
    for ptr in ptrs:
        first = np.zeros(len(ptr) - 1, dtype=np.uint64)
        for i in range(len(ptr) - 1):
            first[i] = len(words)
            lo, hi = int(ptr[i]), int(ptr[i + 1])
            for q in range(lo, lo + (hi - lo) // 4 * 4, 4):
                x = pre[q : q + 4].astype(np.uint64)
                words.append(x[0] | (x[1] << S16) | (x[2] << S32) | (x[3] << S48))
        firsts.append(first)
    return np.array(words, dtype=np.uint64), firsts


@njit(nogil=True)
def _packed_row(w, pre, packed, vk, start, stop, word):
    s0 = s1 = s2 = s3 = 0.0
    q = start
    while q + U4 <= stop:
        p4 = packed[word]
        s0 += w[q] * vk[p4 & M16]
        s1 += w[q + U1] * vk[(p4 >> S16) & M16]
        s2 += w[q + U2] * vk[(p4 >> S32) & M16]
        s3 += w[q + U3] * vk[p4 >> S48]
        q += U4
        word += U1
    while q < stop:
        s0 += w[q] * vk[pre[q]]
        q += U1
    return (s0 + s1) + (s2 + s3)


@njit(nogil=True)
def packed_sum(reps, w, pre, plastic_ptr, fixed_ptr, vk, u, packed, plastic_word, fixed_word):
    for _ in range(reps):
        for i in range(u.shape[0]):
            u[i] = (_packed_row(w, pre, packed, vk, plastic_ptr[i], plastic_ptr[i + 1], plastic_word[i])
                    + _packed_row(w, pre, packed, vk, fixed_ptr[i], fixed_ptr[i + 1], fixed_word[i]))  # fmt: skip


@njit(nogil=True)
def compact_sum(reps, w, pre, ptr, vk, u):
    for _ in range(reps):
        for i in range(u.shape[0]):
            u[i] = rchp._row_dot(w, pre, vk, ptr[i], ptr[i + 1])


def best_us(fn, args, repeat: int) -> float:
    """Best of 5 of ``repeat`` sums, in microseconds a sum (after one to compile)."""
    fn(1, *args)
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        fn(repeat, *args)
        best = min(best, (time.perf_counter() - t0) / repeat * 1e6)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=60.0, help="session length before the weights are taken")
    ap.add_argument("--repeat", type=int, default=3000, help="sums per timing")
    args = ap.parse_args()
    net = network_after(args.minutes)
    plastic_ptr, fixed_ptr, pre = net._kernel_index
    w, n = net.w, net.params.n_neurons
    vk = net.v * net.kappa
    n_plastic, n_syn = net.n_plastic, len(w)
    live = w != 0.0
    print(f"{n_syn} synapses ({n_plastic} plastic) after {args.minutes:g} min; "
          f"{live[:n_plastic].mean():.0%} of the plastic weights are nonzero; one core")  # fmt: skip
    reference = np.empty(n)
    kernel_sum(1, w, pre, plastic_ptr, fixed_ptr, vk, reference)

    lanes = np.zeros(n_plastic, dtype=np.uint64)
    lane_start = np.zeros((n, 4), dtype=np.uint64)
    lane_count = np.zeros((n, 4), dtype=np.int64)
    build_lanes(w, plastic_ptr, lanes, lane_start, lane_count)
    packed, (plastic_word, fixed_word) = pack_indices(pre, (plastic_ptr, fixed_ptr))
    post = np.repeat(np.arange(n), np.diff(net.plastic_ptr))
    post = np.concatenate([post, np.repeat(np.arange(n), np.diff(net.fixed_ptr))])
    by_row = np.argsort(post, kind="stable")  # each row's plastic synapses, then its fixed ones
    order = by_row[live[by_row]]
    compact_ptr = np.zeros(n + 1, dtype=np.uint64)
    np.cumsum(np.bincount(post[order], minlength=n), out=compact_ptr[1:])
    variants = [
        ("the kernel's sum (unsigned indices)", kernel_sum, (w, pre, plastic_ptr, fixed_ptr, vk)),
        ("signed int64 positions", signed_sum, (w, net.pre, net.plastic_ptr, net.fixed_ptr, vk)),
        ("zero weights skipped, each term in its partial sum", lane_sum,
         (w, pre, fixed_ptr, vk), (lanes, lane_start, lane_count)),
        ("4 presynaptic indices in one 64-bit load", packed_sum, (w, pre, plastic_ptr, fixed_ptr, vk),
         (packed, plastic_word, fixed_word)),
        ("zero weights skipped, in a new order", compact_sum, (w[order].copy(), pre[order].copy(), compact_ptr, vk)),
    ]  # fmt: skip
    for name, fn, head, *tail in variants:
        u = np.empty(n)
        call_args = (*head, u, *(tail[0] if tail else ()))
        us = best_us(fn, call_args, args.repeat)
        diff = np.abs(u - reference).max()
        same = "same bits" if np.array_equal(u, reference) else f"other bits (max diff {diff:.1e})"
        print(f"  {name:52s}: {us:6.1f} us a sum  ({us * 1e3 / n_syn:.2f} ns a synapse; {same})")


if __name__ == "__main__":
    main()
