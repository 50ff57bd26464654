"""The per-step update of the network (paper Eqs. 1-6), compiled with numba.

One call advances the network by ``n_steps`` steps of ``dt`` with a constant external input
``S`` and a per-step reward ``r``.  Synapses are stored by postsynaptic neuron (CSR, presynaptic
index ascending, so excitatory afferents come first); the plastic afferents of neuron i are
``indptr[i] .. plastic_end[i]``.  Net input (Eq. 5) and plasticity (Eqs. 1-3) of a neuron are
done while its row is in cache.

Order inside step t (state before: v_prev = v(t - dt), v = v(t), weights w(t)):

1. Eq. 4:  m <- m exp(-dt/tau_m) + lambda r(t) + b dt            (clipped to +-m_clip)
2. Eq. 5:  u_i = sum_j w_ji(t) v_j(t) kappa_j + S_i
3. Eq. 1:  RCHP_ji = +alpha if v_j(t - dt) v_i(t) > theta_hi, -beta if < theta_lo
4. Eq. 2:  c_ji <- c_ji exp(-dt/tau_c) + RCHP_ji                     (clipped to +-trace_clip)
5. Eq. 3:  w_ji <- w_ji + weight_dt m c_ji                          (clipped to [0, w_max])
6. thresholds: FIFO of per-step event counts over rate_window; eta dt steps
7. Eq. 6:  v_i(t + dt) = tanh(gamma u_i) + xi_i if u_i >= 0 else xi_i

The exponential decays are the exact solution of the linear parts of Eqs. 2 and 4 over one
step; the event terms enter as impulses (an RCHP event adds alpha to the trace, a reward r adds
lambda r to m).  The weight update is the Euler step of Eq. 3.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# indices into the float constants array passed to the kernel
K_GAMMA, K_ALPHA, K_BETA, K_C_DECAY, K_M_DECAY, K_LAM, K_B_DT, K_WRATE = range(8)
K_WMAX, K_CCLIP, K_MCLIP, K_ETA_DT, K_HIGH_COUNT, K_LOW_COUNT, K_THLO_MAX, K_THHI_MIN = range(8, 16)
K_ADAPT = 16  # 1.0: thresholds adapt; 0.0: held fixed (the "no rarity" control)
N_CONSTANTS = 17

# indices into the float state array
S_M, S_THETA_HI, S_THETA_LO = range(3)
# indices into the int state array
I_FIFO_POS, I_CORR_SUM, I_DECORR_SUM, I_STEP = range(4)


@njit(cache=True, fastmath=False, nogil=True)
def advance(
    n_steps: int,
    indptr: np.ndarray,
    pre: np.ndarray,
    plastic_end: np.ndarray,
    kappa: np.ndarray,
    w: np.ndarray,
    c: np.ndarray,
    v_prev: np.ndarray,
    v: np.ndarray,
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
    """Advance ``n_steps`` steps in place; record output-group means, m, thresholds, counts."""
    n = v.shape[0]
    u = np.empty(n)
    # the constants under the paper's names (the array only carries them into the kernel)
    gamma, alpha, beta = k[K_GAMMA], k[K_ALPHA], k[K_BETA]
    c_decay, m_decay = k[K_C_DECAY], k[K_M_DECAY]  # exp(-dt / tau_c), exp(-dt / tau_m)
    lambda_, b_dt, weight_dt = k[K_LAM], k[K_B_DT], k[K_WRATE]
    w_max, trace_clip, m_clip = k[K_WMAX], k[K_CCLIP], k[K_MCLIP]
    eta_dt, high_count, low_count = k[K_ETA_DT], k[K_HIGH_COUNT], k[K_LOW_COUNT]
    theta_lo_max, theta_hi_min, adapt = k[K_THLO_MAX], k[K_THHI_MIN], k[K_ADAPT] > 0.0
    fifo_len = fifo_corr.shape[0]
    vk = np.empty(n)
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
        n_corr = 0
        n_decorr = 0
        for i in range(n):
            split = plastic_end[i]
            s = S[i]
            vi = v[i]
            # the extreme products v_j(t - dt) v_i(t) of this row; when neither crosses a
            # threshold, no synapse of the row has an event (same products, same decisions)
            hi_prod = vi * vp_max if vi >= 0.0 else vi * vp_min
            lo_prod = vi * vp_min if vi >= 0.0 else vi * vp_max
            events = not (hi_prod <= th_hi and lo_prod >= th_lo)
            for q in range(indptr[i], split):
                j = pre[q]
                wq = w[q]
                s += wq * vk[j]  # Eq. 5, with w(t) and v(t)
                cq = c[q] * c_decay  # Eq. 2 (decay only shrinks |c|: clip after events)
                if events:
                    prod = v_prev[j] * vi  # Eq. 1: v_j(t - t_pt) v_i(t)
                    if prod > th_hi:
                        cq += alpha
                        n_corr += 1
                        if cq > trace_clip:
                            cq = trace_clip
                    elif prod < th_lo:
                        cq -= beta
                        n_decorr += 1
                        if cq < -trace_clip:
                            cq = -trace_clip
                c[q] = cq
                wq += step_w * cq  # Eq. 3
                if wq > w_max:
                    wq = w_max
                elif wq < 0.0:
                    wq = 0.0
                w[q] = wq
            for q in range(split, indptr[i + 1]):
                s += w[q] * vk[pre[q]]  # Eq. 5, fixed synapses
            u[i] = s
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
