"""The values of the other learning rules, chosen on tuning seeds that rps-compare never reports.

Each rule's open values are tried on a grid, on task ``rps`` under the paper's condition with a
person's touch (rps_experiments.compare), seeds 1000-1003 (rps-compare reports seeds 0-9), and
the grid point with the fewest errors per hour is the default in ``rps_learner/params.py``.
Prints one table per rule: value(s), errors per hour mean (min-max), accuracy in the last 10 min.

Usage: ``.venv/bin/python bench/tune_rules.py [--minutes 60] [--seeds 4] [--workers 2]``
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace

import numpy as np
from rps_common.protocol import TrialProtocol
from rps_experiments.compare import Condition, _run_cell
from rps_experiments.jobs import run_jobs
from rps_learner.params import LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy

TUNING_SEED = 1000
GRIDS = {
    "hebbian": {"hebbian_rate": (0.003, 0.01, 0.03, 0.1, 0.3, 1.0)},
    "eh": {"eh_rate": (0.03, 0.1, 0.3, 1.0, 3.0, 10.0)},
    "td": {"td_rate": (0.1, 0.3, 0.6, 1.0), "td_beta": (2.0, 5.0, 10.0, 20.0, 50.0)},
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rules", nargs="+", default=list(GRIDS), choices=list(GRIDS))
    args = ap.parse_args()
    tutor = Condition("paper", 0.0).tutor(TutorPolicy())
    jobs, points = {}, {}
    for rule in args.rules:
        names = list(GRIDS[rule])
        for values in itertools.product(*GRIDS[rule].values()):
            setting = dict(zip(names, values, strict=True))
            label = f"{rule} " + ", ".join(f"{k}={v:g}" for k, v in setting.items())
            points[label] = rule
            learner = replace(LearnerParams(), rule=rule, **setting)
            for i in range(args.seeds):
                jobs[f"{label}|{i}"] = dict(seed=TUNING_SEED + i, minutes=args.minutes, learner=learner,
                                            protocol=TrialProtocol(), tutor=tutor, task="rps")  # fmt: skip
    results = run_jobs(_run_cell, jobs, workers=args.workers, desc="tuning runs")
    scale = 60.0 / args.minutes
    for rule in args.rules:
        print(f"\n| {rule} | errors per hour, mean (min-max) | accuracy, last 10 min |\n|---|---|---|")
        for label in [p for p, r in points.items() if r == rule]:
            runs = [results[f"{label}|{i}"] for i in range(args.seeds)]
            errors = np.array([r["errors"] for r in runs]) * scale
            late = np.mean([r["accuracy_last_10min"] for r in runs])
            spread = f"{errors.mean():.1f} ({errors.min():.0f}-{errors.max():.0f})"
            print(f"| {label.split(' ', 1)[1]} | {spread} | {late:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
