"""Brian2 peer of bench/learner_speed.py: the same network and equations, run by Brian2.

Usage (from learner_speed.py): ``brian2_peer.py NET.npz``; NET.npz holds the network and the
per-step inputs (input group, action fed back, reward; -1 for none).  Prints "<factor> <target>".
"""

from __future__ import annotations

import json
import math
import sys
import time

import brian2 as b2
import numpy as np


def main() -> None:
    data = np.load(sys.argv[1])
    P = json.loads(str(data["params"]))
    stimulus, action, reward = data["stimulus"], data["action"], data["reward"]
    steps = len(stimulus)
    input_groups, output_groups = data["input_groups"], data["output_groups"]
    plastic_mask = data["plastic"]
    b2.prefs.logging.console_log_level = "WARNING"
    target = "cython"
    b2.prefs.codegen.target = target
    dt = P["dt"] * b2.second
    b2.defaultclock.dt = dt
    G = b2.NeuronGroup(P["n_neurons"], """
        u = u_syn + S : 1
        u_syn : 1
        kappa : 1 (constant)
        S : 1
        v_prev : 1
        v : 1
        """)  # fmt: skip
    G.kappa = data["kappa"]
    G.run_regularly("v_prev = v\nv = int(u >= 0) * tanh(gamma * u) + noise * (2 * rand() - 1)",
                    when="end")
    ns = {"alpha": P["alpha"], "beta": P["beta"], "c_decay": math.exp(-P["dt"] / P["tau_c"]),
          "cclip": P["trace_clip"], "wr": P["weight_dt"], "wmax": P["w_max"],
          "gamma": P["gamma"], "noise": P["noise"]}  # fmt: skip
    syn = b2.Synapses(G, G, """
        w : 1
        c : 1
        plastic : 1 (constant)
        th_hi : 1 (shared)
        th_lo : 1 (shared)
        m : 1 (shared)
        u_syn_post = w * v_pre * kappa_pre : 1 (summed)
        """)  # fmt: skip
    syn.connect(i=data["pre"].astype(int), j=data["post"].astype(int))
    syn.w = data["w"]
    syn.plastic = plastic_mask.astype(float)
    syn.run_regularly("""
        hi = int(v_prev_pre * v_post > th_hi) * plastic
        lo = int(v_prev_pre * v_post < th_lo) * plastic
        c = clip(c * c_decay + alpha * hi - beta * lo, -cclip, cclip)
        w = w + plastic * (clip(w + wr * m * c, 0, wmax) - w)
        """, when="before_end")  # fmt: skip
    syn.th_hi, syn.th_lo, syn.m = P["theta_hi0"], P["theta_lo0"], 0.0
    th = {"hi": P["theta_hi0"], "lo": P["theta_lo0"], "m": 0.0}
    n_plastic = float(data["n_plastic"])
    window = int(P["rate_window"] / P["dt"])
    fifo = np.zeros((window, 2))
    m_decay = math.exp(-P["dt"] / P["tau_m"])
    high = P["rate_high"] * P["rate_window"] * n_plastic / 100
    low = P["rate_low"] * P["rate_window"] * n_plastic / 100
    eta = P["eta"] * P["dt"]
    state = {"t": 0}

    @b2.network_operation(dt=dt, when="after_end")
    def adapt() -> None:
        t = state["t"]
        t_in = min(t, steps - 1)  # the first run (compilation) reuses the schedule's start
        G.S_[:] = 0.0
        if stimulus[t_in] >= 0:
            G.S_[input_groups[stimulus[t_in]]] = P["input_strength"]
        if action[t_in] >= 0:
            G.S_[output_groups[action[t_in]]] += P["action_feedback"]
        prod = syn.v_prev_pre[:] * syn.v_post[:]
        fifo[t % window] = ((prod > th["hi"]) & plastic_mask).sum(), ((prod < th["lo"]) & plastic_mask).sum()
        corr, decorr = fifo.sum(axis=0)
        th["hi"] += eta if corr > high else (-eta if corr < low else 0.0)
        th["lo"] += -eta if decorr > high else (eta if decorr < low else 0.0)
        th["m"] = min(max(th["m"] * m_decay + P["lambda_"] * reward[t_in], -P["m_clip"]), P["m_clip"])
        syn.th_hi, syn.th_lo, syn.m = th["hi"], th["lo"], th["m"]
        state["t"] = t + 1

    net = b2.Network(G, syn, adapt)
    net.run(10 * dt, namespace=ns)  # code generation and compilation
    state["t"] = 0
    t0 = time.perf_counter()
    net.run(steps * dt, namespace=ns)
    print(f"{steps * P['dt'] / (time.perf_counter() - t0):.2f} {target}")


if __name__ == "__main__":
    main()
