"""``rps-experiment``: the paper's simulation experiment (section III, Fig. 6), offline.

Runs independent simulated teaching sessions (run i uses seed S + i) on all cores, or on a Dask
cluster with ``--scheduler``, then writes ``summary.json``, one CSV of trials and one ``.npz`` of
traces per run, and the figures.  Each run's result is kept in ``OUT/jobs/`` as it finishes, and
``--resume`` with the same ``--out`` runs only those that are missing.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml
from rps_common.protocol import TrialProtocol
from rps_learner.params import RULES, LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy

from rps_common import cli, rules
from rps_experiments.jobs import run_jobs
from rps_experiments.offline_session import TRIAL_COLUMNS, SessionResult, run_session

RUNS_DIR = "jobs"  # under --out: each run's result as it finishes (rps_experiments.jobs), for --resume


def load_config(path: str | Path | None) -> tuple[LearnerParams, TrialProtocol, TutorPolicy]:
    """Read a YAML file with optional sections ``learner``, ``protocol`` and ``tutor``; ValueError
    naming the file and what is wrong."""
    if path is None:
        return LearnerParams(), TrialProtocol(), TutorPolicy()
    try:
        data = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot read params file {path}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"params file {path} must hold a mapping")
    unknown = sorted(set(data) - {"learner", "protocol", "tutor"})
    if unknown:
        raise ValueError(f"params file {path}: unknown section(s) {unknown} (allowed: learner, protocol, tutor)")
    try:
        return (
            LearnerParams.from_mapping(data.get("learner") or {}),
            TrialProtocol.from_mapping(data.get("protocol") or {}),
            TutorPolicy.from_mapping(data.get("tutor") or {}),
        )
    except (TypeError, ValueError, AttributeError) as exc:
        raise ValueError(f"params file {path}: {exc}") from None


def config_or_fail(path: str | Path | None, prog: str) -> tuple[LearnerParams, TrialProtocol, TutorPolicy]:
    """:func:`load_config`, or a one-line error naming ``prog`` and exit 2."""
    try:
        return load_config(path)
    except ValueError as exc:
        cli.fail(prog, str(exc))


def _run_one(job: dict) -> SessionResult:
    return run_session(job["seed"], job["minutes"], job["learner"], job["protocol"], job["tutor"],
                       fixed_thresholds=job["fixed_thresholds"])  # fmt: skip


def run_experiment(
    runs: int,
    minutes: float,
    seed: int,
    workers: int,
    learner: LearnerParams,
    protocol: TrialProtocol,
    tutor: TutorPolicy,
    fixed_thresholds: tuple[float, float] | None = None,
    show_progress: bool = True,
    scheduler: str | None = None,
    results_dir: Path | None = None,
    resume: bool = False,
) -> list[SessionResult]:
    """Run ``runs`` sessions (run i on seed ``seed + i``) with rps_experiments.jobs; results in
    run order."""
    jobs = {f"run_{i:03d}": dict(seed=seed + i, minutes=minutes, learner=learner, protocol=protocol, tutor=tutor,
                                 fixed_thresholds=fixed_thresholds) for i in range(runs)}  # fmt: skip
    done = run_jobs(_run_one, jobs, workers=workers, scheduler=scheduler, results_dir=results_dir, resume=resume,
                    progress=show_progress, desc="runs")  # fmt: skip
    return list(done.values())


def summarize(results: list[SessionResult], minutes: float, wall_s: float, params: dict) -> dict:
    """The ``summary.json`` content."""
    correct = rules.correct_mask()
    per_run = []
    for res in results:
        final = res.pathway_snapshots[-1]
        last10 = res.accuracy_since(max(0.0, minutes * 60.0 - 600.0))
        per_run.append({
            "seed": res.seed,
            "errors": res.errors,
            "trials": len(res.trials),
            "last_error_trial": res.last_error_trial(),
            "accuracy_last_10min": last10,
            "pathways_final": np.round(final, 6).tolist(),
            "correct_mean_final": float(final[correct].mean()),
            "incorrect_mean_final": float(final[~correct].mean()),
            "rare_corr_rate_mean": float(res.rates[:, 0].mean()),
            "rare_decorr_rate_mean": float(res.rates[:, 1].mean()),
            "theta_hi_final": float(res.thresholds[-1, 0]),
            "theta_lo_final": float(res.thresholds[-1, 1]),
        })  # fmt: skip
    errors = np.array([r["errors"] for r in per_run])
    finals = np.array([res.pathway_snapshots[-1] for res in results])
    corr_vals, incorr_vals = finals[:, correct].ravel(), finals[:, ~correct].ravel()
    summary = {
        "runs": per_run,
        "errors_mean": float(errors.mean()),
        "errors_min": int(errors.min()),
        "errors_max": int(errors.max()),
        "runs_98pct_last_10min": int(sum(1 for r in per_run if (r["accuracy_last_10min"] or 0) >= 0.98)),
        "separation": separation(corr_vals, incorr_vals),
        "wall_s": round(wall_s, 3),
        "minutes": minutes,
        "params": params,
    }
    return summary


def separation(correct_values: np.ndarray, incorrect_values: np.ndarray) -> dict:
    """Medians, the fraction of (correct, incorrect) pairs in the right order (AUC) and a
    one-sided Mann-Whitney U test that correct pathways are larger."""
    from scipy.stats import mannwhitneyu

    test = mannwhitneyu(correct_values, incorrect_values, alternative="greater")
    auc = float(test.statistic) / (len(correct_values) * len(incorrect_values))
    return {
        "n_correct": int(len(correct_values)),
        "n_incorrect": int(len(incorrect_values)),
        "median_correct": float(np.median(correct_values)),
        "median_incorrect": float(np.median(incorrect_values)),
        "min_correct": float(np.min(correct_values)),
        "max_incorrect": float(np.max(incorrect_values)),
        "auc": auc,
        "mannwhitney_p": float(test.pvalue),
    }


def write_outputs(out: Path, results: list[SessionResult], summary: dict) -> None:
    """summary.json, runs/run_XX_trials.csv and runs/run_XX_traces.npz."""
    (out / "runs").mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    for i, res in enumerate(results):
        with open(out / "runs" / f"run_{i:02d}_trials.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=TRIAL_COLUMNS)
            writer.writeheader()
            writer.writerows(res.trials)
        np.savez_compressed(
            out / "runs" / f"run_{i:02d}_traces.npz",
            dt=res.dt, modulation=res.modulation.astype(np.float32),
            output_activity=res.output_activity.astype(np.float32),
            thresholds=res.thresholds.astype(np.float32), rates=res.rates.astype(np.float32),
            snapshot_times=res.snapshot_times, pathway_snapshots=res.pathway_snapshots,
        )  # fmt: skip


MAX_RUNS = 100_000  # runs of one experiment: beyond it the job list alone is a memory problem
MAX_MINUTES = 100_000.0  # simulated minutes per run (69 days): the traces of a run are ~1 MB per hour


def add_cluster_arguments(ap: argparse.ArgumentParser) -> None:
    """--workers, --scheduler and --resume, the same for every command that runs jobs."""
    ap.add_argument("--workers", type=cli.integer(1, 1024), default=os.cpu_count() or 1,
                    help="worker processes of the embedded Dask cluster")  # fmt: skip
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="a running Dask scheduler (tcp://HOST:8786) to send the jobs to instead")  # fmt: skip
    ap.add_argument("--resume", action="store_true", help="keep the finished jobs of --out and run the rest")


def output_dir(args: argparse.Namespace, prog: str, kind: str, what: str) -> Path:
    """The --out directory, made (default ``runs/<kind>-<time>``); --resume needs it given."""
    if args.resume and args.out is None:
        cli.fail(prog, f"--resume needs the --out of the {what} to resume")
    out = args.out or Path("runs") / time.strftime(f"{kind}-%Y%m%d-%H%M%S")
    out.mkdir(parents=True, exist_ok=True)
    return out


def build_parser() -> argparse.ArgumentParser:
    """Command-line options."""
    ap = cli.Parser(prog="rps-experiment", description=__doc__, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--runs", type=cli.integer(1, MAX_RUNS), default=10, help="independent runs")
    ap.add_argument("--minutes", type=cli.number(0, MAX_MINUTES, lo_open=True), default=60.0,
                    help="simulated minutes per run")  # fmt: skip
    ap.add_argument("--seed", type=cli.integer(0, 2**31 - 1), default=0, help="run i uses seed SEED + i")
    add_cluster_arguments(ap)
    ap.add_argument("--out", type=cli.out_dir, default=None, help="output directory (default runs/experiment-<time>)")
    ap.add_argument("--params", type=cli.existing, default=None, help="YAML with sections learner / protocol / tutor")
    ap.add_argument("--rule", choices=RULES, default=None,
                    help="learning rule (docs/learning_rules.md; default the params file's, else rchp)")  # fmt: skip
    ap.add_argument("--delay-max", type=cli.number(0, 60), default=None, help="tutor feedback delay upper bound, s")
    ap.add_argument("--delay-min", type=cli.number(0, 60), default=None, help="tutor feedback delay lower bound, s")
    ap.add_argument("--p-missing", type=cli.number(0, 1), default=None, help="probability of no feedback")
    ap.add_argument("--p-wrong", type=cli.number(0, 1), default=None, help="probability of wrong-signed feedback")
    ap.add_argument("--intensity-spread", type=cli.number(0, 0.99), default=None, help="|r| uniform in [1-s, 1+s]")
    ap.add_argument("--fixed-thresholds", type=cli.number(), nargs=2, metavar=("THETA_HI", "THETA_LO"),
                    default=None, help="hold the RCHP thresholds fixed (control without rarity)")  # fmt: skip
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rps-experiment`` / ``ros2 run rps_experiments experiment``."""
    args = build_parser().parse_args(argv)
    learner, protocol, tutor = config_or_fail(args.params, "rps-experiment")
    overrides = {"delay_max": args.delay_max, "delay_min": args.delay_min, "p_missing": args.p_missing,
                 "p_wrong": args.p_wrong, "intensity_spread": args.intensity_spread}  # fmt: skip
    try:
        tutor = replace(tutor, **{k: v for k, v in overrides.items() if v is not None})
        tutor.validate()
    except ValueError as exc:
        cli.fail("rps-experiment", str(exc))
    if args.rule is not None:
        learner = replace(learner, rule=args.rule)
    if args.fixed_thresholds and learner.rule != "rchp":
        cli.fail("rps-experiment", f"--fixed-thresholds holds RCHP's thresholds; rule {learner.rule!r} has none")
    out = output_dir(args, "rps-experiment", "experiment", "experiment")
    start = time.perf_counter()
    results = run_experiment(args.runs, args.minutes, args.seed, args.workers, learner, protocol,
                             tutor, fixed_thresholds=tuple(args.fixed_thresholds) if args.fixed_thresholds else None,
                             show_progress=not args.quiet, scheduler=args.scheduler, results_dir=out / RUNS_DIR,
                             resume=args.resume)  # fmt: skip
    wall = time.perf_counter() - start
    params = {"learner": learner.to_dict(), "protocol": protocol.to_dict(), "tutor": tutor.to_dict(),
              "fixed_thresholds": args.fixed_thresholds, "seed": args.seed, "runs": args.runs}  # fmt: skip
    summary = summarize(results, args.minutes, wall, params)
    write_outputs(out, results, summary)
    if not args.no_plots:
        from rps_experiments import figures

        figures.write_all(out, results, args.minutes)
    sep = summary["separation"]
    print(f"{args.runs} runs x {args.minutes:g} min in {wall:.1f} s wall -> {out}")
    print(f"errors: mean {summary['errors_mean']:.1f}, min {summary['errors_min']}, max {summary['errors_max']}"
          f"; runs with >= 98% correct in the last 10 min: {summary['runs_98pct_last_10min']}/{args.runs}")  # fmt: skip
    print(f"pathways: median correct {sep['median_correct']:.3f} vs incorrect {sep['median_incorrect']:.3f}, "
          f"AUC {sep['auc']:.3f}, Mann-Whitney p = {sep['mannwhitney_p']:.2g}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
