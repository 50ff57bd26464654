"""A dense float64 step of the network in the paper's notation: the oracle the compiled kernel
(:mod:`rps_learner.rchp`) is tested against.

Every weight is an entry of an n x n matrix ``W[j, i]`` (synapse j -> i, zero where there is
none), and one step is a handful of whole-matrix operations in the kernel's order.  It is some
thousand times slower than the kernel and written to be read beside the paper (section II.B).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rps_learner import rchp
from rps_learner.network import RCHPNetwork


@dataclass
class DenseReference:
    """The state of a network as dense arrays, stepped by :meth:`step`."""

    W: np.ndarray  # (n, n) weights w_ji, row j presynaptic, column i postsynaptic
    C: np.ndarray  # (n, n) eligibility traces c_ji
    plastic: np.ndarray  # (n, n) bool: the synapses that learn
    kappa: np.ndarray  # (n,) +1 excitatory, -5 inhibitory
    v: np.ndarray  # v(t)
    v_prev: np.ndarray  # v(t - dt)
    m: float
    theta_hi: float
    theta_lo: float
    fifo: np.ndarray  # (steps in rate_window, 2) rare correlations and decorrelations per step
    fifo_pos: int
    net: RCHPNetwork  # for the parameters and the derived constants
    v_bar: np.ndarray  # eh: v low-passed over eh_tau_v
    m_bar: float  # eh: m low-passed over eh_tau_r

    @classmethod
    def of(cls, net: RCHPNetwork) -> DenseReference:
        """A dense copy of ``net``'s structure and state."""
        n = net.params.n_neurons
        W, C, plastic = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n), dtype=bool)
        W[net.pre, net.post] = net.w
        C[net.pre, net.post] = net.c
        plastic[net.pre[net.plastic], net.post[net.plastic]] = True
        fifo = np.stack([net.fifo_corr, net.fifo_decorr], axis=1).astype(float)
        return cls(W, C, plastic, net.kappa.copy(), net.v.copy(), net.v_prev.copy(), float(net.modulation),
                   *net.thresholds, fifo, int(net.istate[rchp.I_FIFO_POS]), net, net.v_bar.copy(),
                   float(net.fstate[rchp.S_MBAR]))  # fmt: skip

    def step(self, S: np.ndarray, r: float, xi: np.ndarray) -> tuple[int, int]:
        """One step of dt with external input ``S``, reward ``r`` and noise ``xi``; returns the
        numbers of rare correlations and decorrelations."""
        p = self.net.params
        gamma, alpha, beta, lambda_, b = p.gamma, p.alpha, p.beta, p.lambda_, p.b
        tau_c, tau_m, dt = p.tau_c, p.tau_m, p.dt
        # Eq. 4: dm/dt = -m / tau_m + lambda r(t) + b
        self.m = float(np.clip(self.m * math.exp(-dt / tau_m) + lambda_ * r + b * dt, -p.m_clip, p.m_clip))
        # Eq. 5: u_i = sum_j w_ji v_j kappa_j + S_i
        u = self.W.T @ (self.v * self.kappa) + S
        # Eq. 1: RCHP_ji = +alpha if v_j(t - dt) v_i(t) > theta_hi, -beta if < theta_lo
        prod = np.outer(self.v_prev, self.v)
        corr = (prod > self.theta_hi) & self.plastic
        decorr = (prod < self.theta_lo) & self.plastic
        enters, modulation = alpha * corr - beta * decorr, self.m
        if p.rule == "hebbian":  # every product enters the trace
            corr[:], decorr[:] = False, False
            enters = p.hebbian_rate * prod * self.plastic
        elif p.rule == "eh":  # exploratory Hebbian: x_j (v_i - vbar_i), and R - Rbar for R
            corr[:], decorr[:] = False, False
            enters = p.eh_rate * np.outer(self.v_prev, self.v - self.v_bar) * self.plastic
            modulation = self.m - self.m_bar
            a_v, a_m = math.exp(-dt / p.eh_tau_v), math.exp(-dt / p.eh_tau_r)
            self.v_bar = self.v_bar * a_v + (1.0 - a_v) * self.v
            self.m_bar = self.m_bar * a_m + (1.0 - a_m) * self.m
        # Eq. 2: dc/dt = -c / tau_c + RCHP
        self.C = np.clip(self.C * math.exp(-dt / tau_c) + enters, -p.trace_clip, p.trace_clip)
        # Eq. 3: dw/dt = m c, plastic weights in [0, w_max]
        self.W = np.where(self.plastic, np.clip(self.W + p.weight_dt * modulation * self.C, 0.0, p.w_max), self.W)
        # the thresholds keep rare correlations rare: a FIFO of the events of the last rate_window
        n_corr, n_decorr = int(corr.sum()), int(decorr.sum())
        self.fifo[self.fifo_pos] = n_corr, n_decorr
        self.fifo_pos = (self.fifo_pos + 1) % len(self.fifo)
        in_window = self.fifo.sum(axis=0)
        scale = p.rate_window * self.plastic.sum() / 100.0  # % of plastic synapses a second -> events
        eta_dt = p.eta * dt
        if self.net.adapt_thresholds:
            if in_window[0] > p.rate_high * scale:
                self.theta_hi += eta_dt
            elif in_window[0] < p.rate_low * scale:
                self.theta_hi = max(self.theta_hi - eta_dt, p.theta_hi_min)
            if in_window[1] > p.rate_high * scale:
                self.theta_lo -= eta_dt
            elif in_window[1] < p.rate_low * scale:
                self.theta_lo = min(self.theta_lo + eta_dt, p.theta_lo_max)
        # Eq. 6: v_i(t + dt) = tanh(gamma u_i) + xi_i where u_i >= 0, else xi_i
        self.v_prev = self.v
        self.v = np.where(u >= 0.0, np.tanh(gamma * u), 0.0) + xi
        return n_corr, n_decorr
