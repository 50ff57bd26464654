"""The per-step update of the network (paper Eqs. 1-6), compiled with numba.

One call advances the network by ``n_steps`` steps of ``dt`` with a constant external input
``S`` and a per-step reward ``r``.  Synapses are stored by postsynaptic neuron, the plastic ones
first: the plastic afferents of neuron i are ``plastic_ptr[i] .. plastic_ptr[i + 1]`` and its
fixed ones ``fixed_ptr[i] .. fixed_ptr[i + 1]`` (presynaptic index ascending in each), so that
the trace and weight update of Eqs. 2-3 is one pass over contiguous arrays.

Order inside step t (state before: v_prev = v(t - dt), v = v(t), weights w(t)):

1. Eq. 4:  m <- m exp(-dt/tau_m) + lambda r(t) + b dt            (clipped to +-m_clip)
2. Eq. 5:  u_i = sum_j w_ji(t) v_j(t) kappa_j + S_i
3. Eq. 1:  RCHP_ji = +alpha if v_j(t - dt) v_i(t) > theta_hi, -beta if < theta_lo
4. Eq. 2:  c_ji <- c_ji exp(-dt/tau_c) + RCHP_ji                     (clipped to +-trace_clip)
5. Eq. 3:  w_ji <- w_ji + weight_dt m c_ji                          (clipped to [0, w_max])
6. thresholds: FIFO of per-step event counts over rate_window; eta dt steps
7. Eq. 6:  v_i(t + dt) = tanh(gamma u_i) + xi_i if u_i >= 0 else xi_i

Other rules (``K_RULE``; docs/learning_rules.md) change what enters the trace in steps 3-4:

- hebbian: c_ji <- c_ji exp(-dt/tau_c) + hebbian_rate v_j(t - dt) v_i(t), every synapse, every step;
- eh (exploratory Hebbian, Hoerzer et al. 2014): c_ji <- c_ji exp(-dt/tau_c)
  + eh_rate v_j(t - dt) (v_i(t) - vbar_i(t)), and step 5 takes m - mbar for m; vbar and mbar are
  v and m low-passed over eh_tau_v and eh_tau_r, updated after their use.

Neither has events, so the thresholds do not adapt (step 6) and the counts are 0.

The exponential decays are the exact solution of the linear parts of Eqs. 2 and 4 over one
step; the event terms enter as impulses (an RCHP event adds alpha to the trace, a reward r adds
lambda r to m).  The weight update is the Euler step of Eq. 3.

How the work is split, for speed (every result is the same as updating synapse by synapse, in
the order above): steps 2-5 run row by row, one row being the afferents of one postsynaptic
neuron.  Only u_i reads the weights of row i, so the row's traces and weights can be updated
as soon as u_i is summed, while the row is still in the cache.  A row whose extreme products
v_j(t - dt) v_i(t) cross neither threshold has no event; most rows are such, and they take a
vectorisable pass of decay only.  The sum of Eq. 5 runs in 4 partial sums in a fixed order, so
that a run is the same bit for bit on every machine (no fastmath: the compiler may not reorder
it).  ``bench/learner_speed.py`` times it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# indices into the float constants array passed to the kernel
K_GAMMA, K_ALPHA, K_BETA, K_C_DECAY, K_M_DECAY, K_LAM, K_B_DT, K_WRATE = range(8)
K_WMAX, K_CCLIP, K_MCLIP, K_ETA_DT, K_HIGH_COUNT, K_LOW_COUNT, K_THLO_MAX, K_THHI_MIN = range(8, 16)
K_ADAPT = 16  # 1.0: thresholds adapt; 0.0: held fixed (the "no rarity" control)
K_RULE, K_HEBB_RATE, K_VBAR_DECAY, K_MBAR_DECAY = range(17, 21)  # the rule, and the other rules' values
N_CONSTANTS = 21
RULE_RCHP, RULE_HEBBIAN, RULE_EH = 0, 1, 2  # K_RULE: what enters the trace (rps_learner.params.NETWORK_RULES)

# indices into the float state array
S_M, S_THETA_HI, S_THETA_LO, S_MBAR = range(4)
# indices into the int state array
I_FIFO_POS, I_CORR_SUM, I_DECORR_SUM, I_STEP = range(4)


# Synapse indices are unsigned (uint64 positions, uint32 presynaptic neurons): numba wraps a
# signed index that is negative around the array's end, which costs a test and a select at every
# access of the gathers below, more than the access itself; an unsigned index has no such case.
# (The literals are uint64 too: uint64 + int64 is float64 in numba, as in numpy.)
U1, U2, U3, U4 = np.uint64(1), np.uint64(2), np.uint64(3), np.uint64(4)


@njit(cache=True, nogil=True)
def _row_dot(w: np.ndarray, pre: np.ndarray, vk: np.ndarray, start: np.uint64, stop: np.uint64) -> float:
    """sum of w[q] vk[pre[q]] over start..stop in 4 partial sums, added in a fixed order: enough
    independent additions to hide their latency."""
    s0 = s1 = s2 = s3 = 0.0
    q = start
    while q + U4 <= stop:
        s0 += w[q] * vk[pre[q]]
        s1 += w[q + U1] * vk[pre[q + U1]]
        s2 += w[q + U2] * vk[pre[q + U2]]
        s3 += w[q + U3] * vk[pre[q + U3]]
        q += U4
    while q < stop:
        s0 += w[q] * vk[pre[q]]
        q += U1
    return (s0 + s1) + (s2 + s3)


@njit(cache=True, nogil=True, inline="always")
def _set_clipped(q: np.uint64, cq: float, c: np.ndarray, w: np.ndarray, trace_clip: float, w_max: float,
                 step_w: float) -> None:  # fmt: skip
    """Eqs. 2-3 for synapse q, whose new trace before its clip is ``cq``."""
    if cq > trace_clip:
        cq = trace_clip
    elif cq < -trace_clip:
        cq = -trace_clip
    c[q] = cq
    wq = w[q] + step_w * cq
    if wq > w_max:
        wq = w_max
    elif wq < 0.0:
        wq = 0.0
    w[q] = wq


@njit(cache=True, nogil=True)
def _rchp_row(lo: np.uint64, hi: np.uint64, may_have_events: bool, pre: np.ndarray, vi: float, v_prev: np.ndarray,
              c: np.ndarray, w: np.ndarray, th_hi: float, th_lo: float, alpha: float, beta: float,
              c_decay: float, trace_clip: float, w_max: float, step_w: float) -> tuple[int, int]:  # fmt: skip
    """Eqs. 1-3 of RCHP for the plastic synapses lo..hi of one postsynaptic neuron (v_i = ``vi``);
    returns the row's rare correlations and decorrelations.  A row whose extreme products cross
    no threshold (``may_have_events`` false) takes the vectorised pass of decay only."""
    if not may_have_events:
        for q in range(lo, hi):
            cq = c[q] * c_decay
            c[q] = cq
            w[q] = min(max(w[q] + step_w * cq, 0.0), w_max)
        return 0, 0
    n_corr = n_decorr = 0
    for q in range(lo, hi):
        prod = v_prev[pre[q]] * vi  # Eq. 1: v_j(t - t_pt) v_i(t)
        if prod > th_hi:
            cq = c[q] * c_decay + alpha
            n_corr += 1
        elif prod < th_lo:
            cq = c[q] * c_decay - beta
            n_decorr += 1
        else:
            cq = c[q] * c_decay  # decay only shrinks |c|: no clip
            c[q] = cq
            w[q] = min(max(w[q] + step_w * cq, 0.0), w_max)
            continue
        _set_clipped(q, cq, c, w, trace_clip, w_max, step_w)
    return n_corr, n_decorr


@njit(cache=True, nogil=True)
def _every_product_row(lo: np.uint64, hi: np.uint64, post: float, pre: np.ndarray, v_prev: np.ndarray,
                       c: np.ndarray, w: np.ndarray, c_decay: float, trace_clip: float, w_max: float,
                       step_w: float) -> None:  # fmt: skip
    """Eqs. 2-3 of the hebbian and eh rules for the plastic synapses lo..hi of one postsynaptic
    neuron: every product enters its trace (``post``: the rate times v_i, or v_i - vbar_i)."""
    for q in range(lo, hi):
        cq = c[q] * c_decay + post * v_prev[pre[q]]
        _set_clipped(q, cq, c, w, trace_clip, w_max, step_w)


@njit(cache=True, nogil=True)
def advance(
    n_steps: int,
    plastic_ptr: np.ndarray,
    fixed_ptr: np.ndarray,
    pre: np.ndarray,
    kappa: np.ndarray,
    w: np.ndarray,
    c: np.ndarray,
    v_prev: np.ndarray,
    v: np.ndarray,
    v_bar: np.ndarray,
    S: np.ndarray,
    noise: np.ndarray,
    reward: np.ndarray,
    k: np.ndarray,
    fstate: np.ndarray,
    istate: np.ndarray,
    fifo_corr: np.ndarray,
    fifo_decorr: np.ndarray,
    out_groups: np.ndarray,
    rec_out: np.ndarray,
    rec_m: np.ndarray,
    rec_theta: np.ndarray,
    rec_counts: np.ndarray,
) -> None:
    """Advance ``n_steps`` steps in place; record output-group means, m, thresholds, counts.

    ``plastic_ptr`` and ``fixed_ptr`` are uint64, ``pre`` uint32 (see U1 above)."""
    n = v.shape[0]
    u = np.empty(n)
    vk = np.empty(n)
    # the constants under the paper's names (the array only carries them into the kernel)
    gamma, alpha, beta = k[K_GAMMA], k[K_ALPHA], k[K_BETA]
    c_decay, m_decay = k[K_C_DECAY], k[K_M_DECAY]  # exp(-dt / tau_c), exp(-dt / tau_m)
    lambda_, b_dt, weight_dt = k[K_LAM], k[K_B_DT], k[K_WRATE]
    w_max, trace_clip, m_clip = k[K_WMAX], k[K_CCLIP], k[K_MCLIP]
    eta_dt, high_count, low_count = k[K_ETA_DT], k[K_HIGH_COUNT], k[K_LOW_COUNT]
    theta_lo_max, theta_hi_min, adapt = k[K_THLO_MAX], k[K_THHI_MIN], k[K_ADAPT] > 0.0
    rule, hebb_rate = int(k[K_RULE]), k[K_HEBB_RATE]
    vbar_decay, mbar_decay = k[K_VBAR_DECAY], k[K_MBAR_DECAY]  # exp(-dt / eh_tau_v), exp(-dt / eh_tau_r)
    fifo_len = fifo_corr.shape[0]
    n_out = out_groups.shape[0]
    g_size = out_groups.shape[1]
    for t in range(n_steps):
        # Eq. 4: modulation
        m = fstate[S_M] * m_decay + lambda_ * reward[t] + b_dt
        if m > m_clip:
            m = m_clip
        elif m < -m_clip:
            m = -m_clip
        fstate[S_M] = m
        th_hi = fstate[S_THETA_HI]
        th_lo = fstate[S_THETA_LO]
        step_w = weight_dt * m
        vp_max = -np.inf
        vp_min = np.inf
        for j in range(n):
            vk[j] = v[j] * kappa[j]
            if v_prev[j] > vp_max:
                vp_max = v_prev[j]
            if v_prev[j] < vp_min:
                vp_min = v_prev[j]
        if rule != RULE_RCHP:
            step_w = step_w if rule == RULE_HEBBIAN else weight_dt * (m - fstate[S_MBAR])
        n_corr = 0
        n_decorr = 0
        # Row by row (a row is one postsynaptic neuron): Eq. 5 with w(t) and v(t), then Eqs. 1-3
        # for its plastic synapses.  Only u_i reads row i's weights, so updating them right after
        # is the same as updating after every sum, and the row is still in the cache.
        for i in range(n):
            lo, hi = plastic_ptr[i], plastic_ptr[i + 1]
            u[i] = S[i] + (_row_dot(w, pre, vk, lo, hi) + _row_dot(w, pre, vk, fixed_ptr[i], fixed_ptr[i + 1]))
            if lo == hi:
                continue
            vi = v[i]
            if rule == RULE_RCHP:
                # the extreme products v_j(t - dt) v_i(t) of this row; when neither crosses a
                # threshold, no synapse of the row has an event (same products, same decisions)
                hi_prod = vi * vp_max if vi >= 0.0 else vi * vp_min
                lo_prod = vi * vp_min if vi >= 0.0 else vi * vp_max
                events = hi_prod > th_hi or lo_prod < th_lo
                row_corr, row_decorr = _rchp_row(lo, hi, events, pre, vi, v_prev, c, w, th_hi, th_lo, alpha, beta,
                                                 c_decay, trace_clip, w_max, step_w)  # fmt: skip
                n_corr += row_corr
                n_decorr += row_decorr
            else:
                post = hebb_rate * (vi if rule == RULE_HEBBIAN else vi - v_bar[i])
                _every_product_row(lo, hi, post, pre, v_prev, c, w, c_decay, trace_clip, w_max, step_w)
        if rule == RULE_EH:
            for i in range(n):
                v_bar[i] = v_bar[i] * vbar_decay + (1.0 - vbar_decay) * v[i]
            fstate[S_MBAR] = fstate[S_MBAR] * mbar_decay + (1.0 - mbar_decay) * m
        # threshold adaptation on the FIFO of the last rate_window seconds
        pos = istate[I_FIFO_POS]
        corr_sum = istate[I_CORR_SUM] - fifo_corr[pos] + n_corr
        decorr_sum = istate[I_DECORR_SUM] - fifo_decorr[pos] + n_decorr
        fifo_corr[pos] = n_corr
        fifo_decorr[pos] = n_decorr
        istate[I_FIFO_POS] = (pos + 1) % fifo_len
        istate[I_CORR_SUM] = corr_sum
        istate[I_DECORR_SUM] = decorr_sum
        if adapt:
            if corr_sum > high_count:
                th_hi += eta_dt
            elif corr_sum < low_count:
                th_hi -= eta_dt
                if th_hi < theta_hi_min:
                    th_hi = theta_hi_min
            if decorr_sum > high_count:
                th_lo -= eta_dt
            elif decorr_sum < low_count:
                th_lo += eta_dt
                if th_lo > theta_lo_max:
                    th_lo = theta_lo_max
            fstate[S_THETA_HI] = th_hi
            fstate[S_THETA_LO] = th_lo
        # Eq. 6: outputs at t + dt
        for i in range(n):
            v_prev[i] = v[i]
            ui = u[i]
            if ui >= 0.0:
                v[i] = math.tanh(gamma * ui) + noise[t, i]
            else:
                v[i] = noise[t, i]
        for a in range(n_out):
            acc = 0.0
            for g in range(g_size):
                acc += v[out_groups[a, g]]
            rec_out[t, a] = acc / g_size
        rec_m[t] = m
        rec_theta[t, 0] = th_hi
        rec_theta[t, 1] = th_lo
        rec_counts[t, 0] = n_corr
        rec_counts[t, 1] = n_decorr
        istate[I_STEP] += 1
