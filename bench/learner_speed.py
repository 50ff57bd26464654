"""Real-time factor of the learner (simulated seconds per wall second, one core) and of two peers.

All three run the paper's network (800 neurons, p = 0.1, plasticity on, dt = 0.2 s) with the
same equations, driven by the same input protocol (an input group on for 1.6 s every 8 s):

- ours: ``rps_learner`` (CSR synapses, one compiled numba pass per step);
- dense numpy: an 800 x 800 weight matrix stepped with whole-matrix numpy operations, the way
  the authors' Matlab code computes it;
- Brian2 2.9 (in its own venv, ``bash bench/peers/setup_brian2.sh``: it needs numpy < 2): a rate
  model with summed variables and ``run_regularly`` operations; thresholds adapted in a
  ``network_operation`` (``bench/peers/brian2_peer.py``).

Usage: ``.venv/bin/python bench/learner_speed.py [--seconds 600] [--skip-brian2]``
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams  # noqa: E402
from rps_learner.reference import DenseReference  # noqa: E402

P = LearnerParams()
PERIOD, ON = 40, 8  # steps: an input every 8 s, on for 1.6 s


def bench_ours(steps: int) -> float:
    net = RCHPNetwork(P, seed=0)
    net.advance(2)  # compile
    t0 = time.perf_counter()
    done = 0
    while done < steps:
        net.set_input((done // PERIOD) % 9)
        net.advance(ON)
        net.set_input(None)
        net.advance(PERIOD - ON)
        done += PERIOD
    return done * P.dt / (time.perf_counter() - t0)


def bench_dense(steps: int) -> float:
    """The dense float64 reference step (rps_learner.reference, whole-matrix numpy, the way a
    Matlab model runs) on the same protocol."""
    net = RCHPNetwork(P, seed=0)
    ref = DenseReference.of(net)
    rng = np.random.default_rng(0)
    n = P.n_neurons
    S = np.zeros(n)
    t0 = time.perf_counter()
    for t in range(steps):
        S[:] = 0
        if t % PERIOD < ON:
            S[net.input_groups[(t // PERIOD) % 9]] = P.input_strength
        ref.step(S, 0.0, rng.uniform(-P.noise, P.noise, n))
    return steps * P.dt / (time.perf_counter() - t0)


def bench_brian2(steps: int) -> str:
    """Run bench/peers/brian2_peer.py in its own venv (Brian2 2.9 needs numpy < 2)."""
    import json
    import subprocess
    import tempfile
    from dataclasses import asdict

    peer_py = Path(__file__).parent / "peers" / ".venv-brian2" / "bin" / "python"
    if not peer_py.exists():
        return "Brian2 peer venv missing: bash bench/peers/setup_brian2.sh"
    ref = RCHPNetwork(P, seed=0)
    with tempfile.TemporaryDirectory() as tmp:
        net_file = Path(tmp) / "net.npz"
        np.savez(net_file, pre=ref.pre, post=ref.post, w=ref.w, plastic=ref.plastic, kappa=ref.kappa,
                 input_groups=ref.input_groups, n_plastic=ref.n_plastic,
                 params=json.dumps(asdict(P)), period=PERIOD, on=ON)  # fmt: skip
        out = subprocess.run([str(peer_py), str(Path(__file__).parent / "peers" / "brian2_peer.py"),
                              str(net_file), str(steps)], capture_output=True, text=True)  # fmt: skip
    if out.returncode != 0:
        return "Brian2 peer failed: " + out.stderr.strip().splitlines()[-1]
    return out.stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=600.0, help="simulated seconds per measurement")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions for ours (best is reported)")
    ap.add_argument("--skip-brian2", action="store_true")
    args = ap.parse_args()
    steps = int(args.seconds / P.dt) // PERIOD * PERIOD
    ours = max(bench_ours(steps) for _ in range(args.repeat))
    print(f"ours (numba CSR)      : {ours:8.0f} x real time  ({3600 / ours:.2f} s per simulated hour)")
    dense_steps = max(PERIOD, steps // 10)
    dense = bench_dense(dense_steps)
    print(f"dense numpy (Matlab-style): {dense:8.1f} x real time  -> ours is {ours / dense:.0f}x faster")
    if not args.skip_brian2:
        line = bench_brian2(max(PERIOD, steps // 10))
        try:
            factor, target = line.split()
            brian = float(factor)
            print(f"Brian2 2.9 ({target:6s})   : {brian:8.1f} x real time  -> ours is {ours / brian:.0f}x faster")
        except ValueError:
            print(line)


if __name__ == "__main__":
    main()
