"""Speed of the learner as users run it, with two peers timed side by side in the same run.

Rows, all on the paper's network (800 neurons, p = 0.1, plasticity on, dt = 0.2 s):

1. **Experiment protocol** (the benchmark of record): the inputs one ``rps-experiment`` run
   gives the learner (stimuli, answers fed back, the tutor's delayed, missing and wrong rewards),
   recorded once from ``run_session`` and then replayed into each learner:
   - ours: ``RCHPNetwork.advance`` (the compiled kernel, noise drawn as in a run);
   - dense numpy: the dense float64 reference step (``rps_learner.reference``), whole-matrix
     numpy operations the way the authors' Matlab model computes;
   - Brian2 2.9 (its own venv, ``bash bench/peers/setup_brian2.sh``: it needs numpy < 2): a rate
     model with summed variables and ``run_regularly`` operations (``bench/peers/brian2_peer.py``).
2. **Easy protocol**, labelled as such: an input group on for 1.6 s every 8 s, no answers, no
   rewards (activity stays low, so the kernel skips more event tests).
3. **Whole process**: ``rps-experiment --no-plots --quiet`` as a user types it, start-up included:
   one run of the session length on one worker, and 10 runs on every core; then where one run's
   time goes (the same steps in a fresh interpreter, each timed).

Usage: ``.venv/bin/python bench/learner_speed.py [--seconds 3600] [--skip-brian2] [--skip-process]``
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from rps_learner.network import RCHPNetwork  # noqa: E402
from rps_learner.params import LearnerParams  # noqa: E402
from rps_learner.reference import DenseReference  # noqa: E402

from rps_learner import network  # noqa: E402

P = LearnerParams()
PERIOD, ON = 40, 8  # steps of the easy protocol: an input every 8 s, on for 1.6 s
PEER_FRACTION = 10  # the peers run 1/10 of the steps (they are hundreds of times slower)
HERE = Path(__file__).parent


def record_protocol(seconds: float, seed: int = 0) -> list[tuple[int, int, int, np.ndarray]]:
    """The kernel calls of one ``run_session``: (steps, input group or -1, action fed back or -1,
    reward per step)."""
    from rps_experiments.offline_session import run_session

    calls: list[tuple[int, int, int, np.ndarray]] = []
    kernel = network.RCHPNetwork._run_kernel

    def spy(self, n_steps, noise, reward):
        stim = -1 if self.active_input is None else self.active_input
        action = -1 if self.active_action is None else self.active_action
        calls.append((n_steps, stim, action, reward.copy()))
        return kernel(self, n_steps, noise, reward)

    network.RCHPNetwork._run_kernel = spy
    try:
        run_session(seed, seconds / 60.0)
    finally:
        network.RCHPNetwork._run_kernel = kernel
    return [c for c in calls if c[0] > 0]


def easy_protocol(steps: int) -> list[tuple[int, int, int, np.ndarray]]:
    """An input group on for ON steps every PERIOD steps; no answers, no rewards."""
    calls = []
    for start in range(0, steps, PERIOD):
        calls.append((ON, (start // PERIOD) % 9, -1, np.zeros(ON)))
        calls.append((PERIOD - ON, -1, -1, np.zeros(PERIOD - ON)))
    return calls


def per_step(calls, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The first ``steps`` steps of ``calls`` as per-step input group, action and reward."""
    stim = np.concatenate([np.full(n, s) for n, s, _, _ in calls])[:steps]
    action = np.concatenate([np.full(n, a) for n, _, a, _ in calls])[:steps]
    reward = np.concatenate([r for *_, r in calls])[:steps]
    return stim, action, reward


def replay(net: RCHPNetwork, calls) -> None:
    """Feed ``calls`` (``record_protocol``, ``easy_protocol``) into ``net``."""
    for n, stim, action, reward in calls:
        net.set_input(None if stim < 0 else int(stim))
        net.set_action_feedback(None if action < 0 else int(action))
        net.advance(n, reward)


def bench_ours(calls) -> float:
    """Real-time factor of RCHPNetwork.advance over ``calls`` (a fresh network, kernel loaded)."""
    net = RCHPNetwork(P, seed=0)
    net.compile_kernels()
    t0 = time.perf_counter()
    replay(net, calls)
    steps = sum(c[0] for c in calls)
    return steps * P.dt / (time.perf_counter() - t0)


def bench_dense(stim, action, reward) -> float:
    """The dense float64 reference step on the same per-step inputs."""
    net = RCHPNetwork(P, seed=0)
    ref = DenseReference.of(net)
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    for t in range(len(stim)):
        net.set_input(None if stim[t] < 0 else int(stim[t]))
        net.set_action_feedback(None if action[t] < 0 else int(action[t]))
        ref.step(net.S, float(reward[t]), rng.uniform(-P.noise, P.noise, P.n_neurons))
    return len(stim) * P.dt / (time.perf_counter() - t0)


def bench_brian2(stim, action, reward) -> float | str:
    """bench/peers/brian2_peer.py in its own venv on the same per-step inputs."""
    peer_py = HERE / "peers" / ".venv-brian2" / "bin" / "python"
    if not peer_py.exists():
        return "Brian2 peer venv missing: bash bench/peers/setup_brian2.sh"
    ref = RCHPNetwork(P, seed=0)
    with tempfile.TemporaryDirectory() as tmp:
        net_file = Path(tmp) / "net.npz"
        np.savez(net_file, pre=ref.pre, post=ref.post, w=ref.w, plastic=ref.plastic, kappa=ref.kappa,
                 input_groups=ref.input_groups, output_groups=ref.output_groups, n_plastic=ref.n_plastic,
                 params=json.dumps(asdict(P)), stimulus=stim, action=action, reward=reward)  # fmt: skip
        out = subprocess.run([str(peer_py), str(HERE / "peers" / "brian2_peer.py"), str(net_file)],
                             capture_output=True, text=True)  # fmt: skip
    if out.returncode != 0:
        return "Brian2 peer failed: " + (out.stderr.strip().splitlines() or ["?"])[-1]
    return float(out.stdout.split()[0])


def whole_process(runs: int, seconds: float, workers: int) -> float:
    """Wall seconds of ``rps-experiment`` as a user runs it (best of two)."""
    exe = Path(sys.executable).with_name("rps-experiment")
    best = float("inf")
    for _ in range(2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            subprocess.run([str(exe), "--runs", str(runs), "--minutes", f"{seconds / 60:g}", "--workers",
                            str(workers), "--no-plots", "--quiet", "--out", tmp], check=True,
                           stdout=subprocess.DEVNULL)  # fmt: skip
            best = min(best, time.perf_counter() - t0)
    return best


STARTUP_STEPS = """
import time
t = [time.perf_counter()]
def lap(name):
    now = time.perf_counter(); print(f"{now - t[0]:.3f} {name}"); t[0] = now
import numpy; lap("python and numpy")
import numba; lap("numba import")
from rps_experiments import experiment; lap("the project's modules")
from rps_learner.network import RCHPNetwork
net = RCHPNetwork(seed=0); lap("network built")
net.compile_kernels(); lap("kernel loaded from numba's cache")
from rps_experiments.offline_session import run_session
run_session(0, MINUTES); lap("the session")
import scipy.stats; lap("scipy.stats, for the summary's Mann-Whitney test")
"""


def startup_breakdown(seconds: float) -> list[tuple[float, str]]:
    """Where one run's wall time goes, step by step in a fresh interpreter (best of two each)."""
    best: dict[str, float] = {}
    for _ in range(2):
        code = STARTUP_STEPS.replace("MINUTES", repr(seconds / 60.0))
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            value, name = line.split(" ", 1)
            best[name] = min(best.get(name, float("inf")), float(value))
    return [(value, name) for name, value in best.items()]


def row(name: str, ours: float, calls, skip_brian2: bool) -> None:
    steps = sum(c[0] for c in calls)
    peer_steps = max(PERIOD, steps // PEER_FRACTION)
    stim, action, reward = per_step(calls, peer_steps)
    dense = bench_dense(stim, action, reward)
    print(f"{name}")
    print(f"  ours (numba CSR)          : {ours:8.0f} x real time  ({3600 / ours:.2f} s per simulated hour, "
          f"{P.dt / ours * 1e6:.0f} us a step)")  # fmt: skip
    print(f"  dense numpy (Matlab-style): {dense:8.1f} x real time  -> ours is {ours / dense:.0f}x faster")
    if not skip_brian2:
        brian = bench_brian2(stim, action, reward)
        if isinstance(brian, str):
            print(f"  {brian}")
        else:
            print(f"  Brian2 2.9 (cython)       : {brian:8.1f} x real time  -> ours is {ours / brian:.0f}x faster")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=3600.0, help="simulated seconds of the session")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions for ours (best is reported)")
    ap.add_argument("--skip-brian2", action="store_true")
    ap.add_argument("--skip-process", action="store_true", help="skip the whole-process rows")
    args = ap.parse_args()
    experiment = record_protocol(args.seconds)
    steps = sum(c[0] for c in experiment)
    easy = easy_protocol(steps // PERIOD * PERIOD)
    ours_exp = max(bench_ours(experiment) for _ in range(args.repeat))
    ours_easy = max(bench_ours(easy) for _ in range(args.repeat))
    print(f"{args.seconds:g} simulated s, {steps} steps; one core")
    row("experiment protocol (run_session seed 0: tutor, answers, delayed rewards)", ours_exp, experiment,
        args.skip_brian2)  # fmt: skip
    row("easy protocol (input 1.6 s every 8 s, no answers or rewards)", ours_easy, easy, args.skip_brian2)
    if not args.skip_process:
        cores = os.cpu_count() or 1
        one = whole_process(1, args.seconds, 1)
        ten = whole_process(10, args.seconds, cores)
        print("whole process, rps-experiment --no-plots --quiet (start-up included, best of 2)")
        print(f"  --runs 1 --workers 1       : {one:6.2f} s  ({args.seconds / one:.0f} x real time)")
        print(f"  --runs 10 --workers {cores:<2d}      : {ten:6.2f} s")
        print("where one run goes (fresh interpreter, best of 2)")
        for value, name in startup_breakdown(args.seconds):
            print(f"  {name:50s}: {value:5.2f} s")


if __name__ == "__main__":
    main()
