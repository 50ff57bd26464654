"""``rps-compare``: every learning rule on every task over the tutor's conditions, in one table.

Each rule (``rps_learner.learners``) meets the same tutor, seeds and tasks
(``rps_experiments.tasks``).  A cell is (rule, task, condition); its runs use the experiment's
seeding (run i on seed ``SEED + i``), so ``rchp`` on ``rps`` under the paper's condition is
``rps-experiment --intensity-spread 0.5`` run for run.  The conditions vary one factor at a time
from the paper's (feedback delay uniform in [0, 5] s, none missing, none wrong): the delay's upper
bound, ``p_missing`` and ``p_wrong``; the touch's intensity varies as a person's throughout.

Writes ``compare.json`` (every run's figures and each cell's summary), ``compare.csv`` (one row
per cell and measure), ``compare.md`` (each task's headline measure, rule by condition) and
``compare_<task>.png`` (the task's measure against each factor, one
line per rule, the 10-run range as a band).  The jobs run as ``rps-experiment``'s do
(rps_experiments.jobs: ``--workers``, ``--scheduler``, ``--resume``).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from rps_common.protocol import TrialProtocol
from rps_learner.params import RULES, LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy

from rps_common import cli
from rps_experiments.experiment import RUNS_DIR, add_cluster_arguments, config_or_fail, output_dir
from rps_experiments.jobs import run_jobs
from rps_experiments.offline_session import run_session
from rps_experiments.tasks import EXTINCTION_AFTER_S, TASKS

HUMAN_INTENSITY_SPREAD = 0.5  # |r| uniform in [0.5, 1.5]: a person's touches vary in length and
#   pressure; the paper gives no figure, and up to 0.9 costs RCHP at most one error an hour
#   (docs/robustness.md), so the bench does not hinge on it
PAPER = {"delay_max": 5.0, "p_missing": 0.0, "p_wrong": 0.0}  # the paper's simulated tutor
FACTORS = {"delay_max": (0.0, 5.0, 10.0, 20.0), "p_missing": (0.0, 0.2, 0.4), "p_wrong": (0.0, 0.1, 0.2)}
EXTINCTION_WINDOW = 20  # answers in the running accuracy that says whether learned answers last
EXTINCTION_LEVEL = 0.6  # below it they no longer do: halfway between learned (>= 0.9) and chance (1/3)
MEASURES = {"rps": "errors", "reversal": "errors_after_reversal", "extinction": "minutes_lasting",
            "rpsls": "errors"}  # fmt: skip
#   the headline measure of each task (every run's other measures are in compare.json)


@dataclass(frozen=True)
class Condition:
    """One tutor condition: the paper's, or one factor moved from it."""

    factor: str  # "paper", or the factor moved
    value: float

    @property
    def name(self) -> str:
        """``paper`` or ``factor=value``."""
        return "paper" if self.factor == "paper" else f"{self.factor}={self.value:g}"

    def tutor(self, base: TutorPolicy) -> TutorPolicy:
        """The tutor of this condition."""
        values = dict(PAPER, intensity_spread=HUMAN_INTENSITY_SPREAD)
        if self.factor != "paper":
            values[self.factor] = self.value
        return replace(base, delay_min=0.0, **values)


def conditions(which: str = "all") -> list[Condition]:
    """The paper's condition, then (``all``) each factor's other values."""
    out = [Condition("paper", 0.0)]
    if which == "all":
        out += [Condition(f, v) for f, values in FACTORS.items() for v in values if v != PAPER[f]]
    return out


def measure_run(task: str, t_go: np.ndarray, correct: np.ndarray, minutes: float) -> dict:
    """A run's figures: errors and the late accuracy, and the task's own measures."""
    duration = minutes * 60.0
    late = correct[t_go >= max(0.0, duration - 600.0)]
    out = {"trials": int(len(correct)), "errors": int((~correct).sum()),
           "accuracy_last_10min": float(late.mean()) if len(late) else None}  # fmt: skip
    if task == "reversal":
        after = t_go >= duration / 2
        out["errors_before_reversal"] = int((~correct[~after]).sum())
        out["errors_after_reversal"] = int((~correct[after]).sum())
    if task == "extinction":
        before, after = t_go < EXTINCTION_AFTER_S, t_go >= EXTINCTION_AFTER_S
        out["errors_with_feedback"] = int((~correct[before]).sum())
        out["accuracy_without_feedback"] = float(correct[after].mean()) if after.any() else None
        out["minutes_lasting"] = _minutes_lasting(t_go, correct, duration)
    return out


def _minutes_lasting(t_go: np.ndarray, correct: np.ndarray, duration: float) -> float:
    """Minutes from the end of feedback until the accuracy over the last EXTINCTION_WINDOW
    answers first falls below EXTINCTION_LEVEL; the whole remaining run if it never does."""
    for i in np.flatnonzero(t_go >= EXTINCTION_AFTER_S):
        if i + 1 >= EXTINCTION_WINDOW and correct[i + 1 - EXTINCTION_WINDOW : i + 1].mean() < EXTINCTION_LEVEL:
            return round(float(t_go[i] - EXTINCTION_AFTER_S) / 60.0, 3)
    return round(max(0.0, duration - EXTINCTION_AFTER_S) / 60.0, 3)


def _run_cell(job: dict) -> dict:
    """One run of one cell: its measures, and each answer's time and correctness."""
    res = run_session(job["seed"], job["minutes"], job["learner"], job["protocol"], job["tutor"], task=job["task"])
    t_go = np.array([t["t_go"] for t in res.trials])
    correct = np.array([bool(t["correct"]) for t in res.trials], dtype=bool)
    return {"seed": job["seed"], **measure_run(job["task"], t_go, correct, job["minutes"]),
            "t_go": t_go.round(3).tolist(), "correct": correct.astype(int).tolist()}  # fmt: skip


def make_jobs(rules: list[str], tasks: list[str], conds: list[Condition], runs: int, minutes: float, seed: int,
              learner: LearnerParams, protocol: TrialProtocol, tutor: TutorPolicy) -> dict[str, dict]:  # fmt: skip
    """Every run of every cell, keyed ``rule.task.condition.run``, condition by condition: a
    comparison stopped early (and resumed with ``--resume``) has whole conditions for every rule."""
    return {
        f"{rule}.{task}.{cond.name}.{i:03d}": dict(seed=seed + i, minutes=minutes, learner=replace(learner, rule=rule),
                                                   protocol=protocol, tutor=cond.tutor(tutor), task=task)
        for cond in conds for task in tasks for rule in rules for i in range(runs)
    }  # fmt: skip


def summarize(runs: list[dict], measure: str) -> dict:
    """Mean, standard deviation, min and max of ``measure`` over ``runs``."""
    values = np.array([r[measure] for r in runs if r.get(measure) is not None], dtype=float)
    if not len(values):
        return {"n": 0, "mean": None, "sd": None, "min": None, "max": None}
    return {"n": int(len(values)), "mean": round(float(values.mean()), 3),
            "sd": round(float(values.std(ddof=1)), 3) if len(values) > 1 else 0.0,
            "min": round(float(values.min()), 3), "max": round(float(values.max()), 3)}  # fmt: skip


def cell_measures(task: str) -> tuple[str, ...]:
    """The measures a task's cells report, its headline first."""
    own = {"reversal": ("errors_after_reversal", "errors_before_reversal"),
           "extinction": ("minutes_lasting", "accuracy_without_feedback", "errors_with_feedback")}  # fmt: skip
    return (*own.get(task, ()), "errors", "accuracy_last_10min")


def build_table(results: dict[str, dict], rules: list[str], tasks: list[str], conds: list[Condition]) -> list[dict]:
    """One entry per cell: its condition, every measure's summary and its runs."""
    cells = []
    for rule in rules:
        for task in tasks:
            for cond in conds:
                prefix = f"{rule}.{task}.{cond.name}."
                runs = [r for k, r in results.items() if k.startswith(prefix)]
                cells.append({"rule": rule, "task": task, "condition": cond.name, "factor": cond.factor,
                              "value": cond.value, "measure": MEASURES[task],
                              "summary": {m: summarize(runs, m) for m in cell_measures(task)},
                              "runs": runs})  # fmt: skip
    return cells


def write_csv(path: Path, cells: list[dict]) -> None:
    """One row per cell and measure."""
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["rule", "task", "condition", "measure", "n", "mean", "sd", "min", "max"])
        for cell in cells:
            for measure, s in cell["summary"].items():
                writer.writerow([cell["rule"], cell["task"], cell["condition"], measure,
                                 s["n"], s["mean"], s["sd"], s["min"], s["max"]])  # fmt: skip


def markdown_tables(cells: list[dict], rules: list[str], tasks: list[str], conds: list[Condition]) -> str:
    """Per task, its headline measure as mean (min-max): a row per rule, a column per condition."""
    lines = []
    for task in tasks:
        lines += [f"**{task}**: {MEASURES[task].replace('_', ' ')}, mean (min-max)", "",
                  "| rule | " + " | ".join(c.name for c in conds) + " |", "|---" * (len(conds) + 1) + "|"]  # fmt: skip
        for rule in rules:
            row = []
            for cond in conds:
                cell = next(c for c in cells if (c["rule"], c["task"], c["condition"]) == (rule, task, cond.name))
                s = cell["summary"][MEASURES[task]]
                row.append("—" if not s["n"] else f"{s['mean']:g} ({s['min']:g}-{s['max']:g})")
            lines.append(f"| {rule} | " + " | ".join(row) + " |")
        lines.append("")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    """Command-line options."""
    ap = cli.Parser(prog="rps-compare", description=__doc__, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--rules", nargs="+", choices=RULES, default=list(RULES), help="learning rules")
    ap.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS), help="tasks")
    ap.add_argument("--conditions", choices=("all", "paper"), default="all",
                    help="every factor's values, or the paper's condition alone")  # fmt: skip
    ap.add_argument("--runs", type=cli.integer(1, 10_000), default=10, help="runs per cell")
    ap.add_argument("--minutes", type=cli.number(0, 100_000, lo_open=True), default=60.0,
                    help="simulated minutes per run")  # fmt: skip
    ap.add_argument("--seed", type=cli.integer(0, 2**31 - 1), default=0, help="run i uses seed SEED + i")
    ap.add_argument("--params", type=cli.existing, default=None, help="YAML with sections learner / protocol / tutor")
    add_cluster_arguments(ap)
    ap.add_argument("--out", type=cli.out_dir, default=None, help="output directory (default runs/compare-<time>)")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rps-compare``."""
    args = build_parser().parse_args(argv)
    learner, protocol, tutor = config_or_fail(args.params, "rps-compare")
    if "extinction" in args.tasks and args.minutes * 60.0 <= EXTINCTION_AFTER_S:
        cli.fail("rps-compare", f"extinction needs --minutes above {EXTINCTION_AFTER_S / 60:g} (feedback stops then)")
    rules, tasks = list(dict.fromkeys(args.rules)), list(dict.fromkeys(args.tasks))
    conds = conditions(args.conditions)
    out = output_dir(args, "rps-compare", "compare", "comparison")
    jobs = make_jobs(rules, tasks, conds, args.runs, args.minutes, args.seed, learner, protocol, tutor)
    start = time.perf_counter()
    results = run_jobs(_run_cell, jobs, workers=args.workers, scheduler=args.scheduler, results_dir=out / RUNS_DIR,
                       resume=args.resume, progress=not args.quiet, desc="runs")  # fmt: skip
    wall = time.perf_counter() - start
    cells = build_table(results, rules, tasks, conds)
    report = {"rules": rules, "tasks": tasks, "conditions": [c.name for c in conds], "runs": args.runs,
              "minutes": args.minutes, "seed": args.seed, "wall_s": round(wall, 1),
              "human_intensity_spread": HUMAN_INTENSITY_SPREAD, "measures": MEASURES,
              "learner": learner.to_dict(), "protocol": protocol.to_dict(), "cells": cells}  # fmt: skip
    (out / "compare.json").write_text(json.dumps(report, indent=1) + "\n")
    write_csv(out / "compare.csv", cells)
    (out / "compare.md").write_text(markdown_tables(cells, rules, tasks, conds))
    if not args.no_plots:
        from rps_experiments.compare_figures import write_figures

        write_figures(out, cells, rules, tasks)
    print(f"{len(jobs)} runs ({len(rules)} rules x {len(tasks)} tasks x {len(conds)} conditions x {args.runs}) "
          f"in {wall:.0f} s -> {out}")  # fmt: skip
    for cell in cells:
        if cell["condition"] == "paper":
            s = cell["summary"][cell["measure"]]
            print(f"{cell['rule']:8s} {cell['task']:10s} {cell['measure']:22s} mean {s['mean']} "
                  f"(range {s['min']}-{s['max']})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
