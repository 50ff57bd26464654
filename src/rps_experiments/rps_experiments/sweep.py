"""``rps-sweep``: how learning degrades as one value of the tutor (or the model) gets worse.

Runs ``rps-experiment``'s runs (same seeds for every value, so values are compared on the same
networks and trial sequences) for each value of one factor, and writes ``sweep.json`` and
``sweep.png`` (cumulative errors over the run per value; errors and last-10-min accuracy against
the value).  The runs go to rps_experiments.jobs (an embedded Dask cluster, or ``--scheduler``),
each kept in ``OUT/jobs/`` as it finishes for ``--resume``.

``--plot A/sweep.json B/sweep.json --out F.png`` overlays finished sweeps, for example a delay
sweep at the paper's rarity against one with rarer correlations.

Factors are ``section.name`` with section ``tutor`` (p_missing, p_wrong, delay_max,
intensity_spread, ...), ``learner`` (mu, ...) or ``protocol``; ``--set`` fixes other values for
the whole sweep, e.g. ``--set learner.mu=0.25 learner.rate_high=1.25 learner.rate_low=0.05``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from rps_common.records import typed_values

from rps_common import cli
from rps_experiments.experiment import (
    MAX_MINUTES,
    MAX_RUNS,
    RUNS_DIR,
    _run_one,
    add_cluster_arguments,
    load_config,
    summarize,
)
from rps_experiments.jobs import run_jobs
from rps_experiments.offline_session import SessionResult

SECTIONS = ("learner", "protocol", "tutor")
CURVE_BIN_S = 60.0  # s, resolution of the cumulative-error curves in sweep.json


def parse_assignment(text: str) -> tuple[str, str, float]:
    """``section.name=value`` -> (section, name, value), refusing anything else clearly."""
    target, sep, value = text.partition("=")
    if not sep:
        raise ValueError(f"--set {text!r}: expected section.name=value")
    section, name = parse_factor(target)
    try:
        return section, name, float(value)
    except ValueError:
        raise ValueError(f"--set {text!r}: value {value!r} is not a number") from None


def parse_factor(text: str) -> tuple[str, str]:
    """``section.name`` -> (section, name)."""
    section, sep, name = text.partition(".")
    if not sep or section not in SECTIONS or not name:
        raise ValueError(f"{text!r}: expected section.name with section one of {', '.join(SECTIONS)}")
    return section, name


def check_name(config: dict[str, Any], section: str, name: str) -> None:
    """Raise ``ValueError`` if ``config[section]`` has no value ``name``."""
    known = config[section].to_dict()
    if name not in known:
        raise ValueError(f"{section} has no value {name!r} (known: {', '.join(known)})")


def with_values(config: dict[str, Any], assignments: list[tuple[str, str, Any]]) -> dict[str, Any]:
    """A copy of ``config`` (section -> frozen dataclass) with the assignments applied and checked."""
    config = dict(config)
    for section, name, value in assignments:
        check_name(config, section, name)
        current = config[section]
        config[section] = replace(current, **typed_values(type(current), {name: value}, section))
    for section in SECTIONS:
        config[section].validate()
    return config


def cumulative_errors(results: list[SessionResult], minutes: float) -> np.ndarray:
    """(runs, bins) errors made up to the end of each CURVE_BIN_S bin."""
    edges = np.arange(CURVE_BIN_S, minutes * 60.0 + 1e-9, CURVE_BIN_S)
    curves = np.zeros((len(results), len(edges)))
    for i, res in enumerate(results):
        wrong_at = np.array([t["t_go"] for t in res.trials if not t["correct"]])
        curves[i] = np.searchsorted(np.sort(wrong_at), edges, side="right")
    return curves


def point_summary(value: float, results: list[SessionResult], minutes: float, wall_s: float) -> dict:
    """What the sweep keeps of one value."""
    s = summarize(results, minutes, wall_s, params={})
    late = [r["accuracy_last_10min"] for r in s["runs"]]
    return {
        "value": value,
        "errors_mean": s["errors_mean"],
        "errors_min": s["errors_min"],
        "errors_max": s["errors_max"],
        "errors": [r["errors"] for r in s["runs"]],
        "accuracy_last_10min_mean": float(np.mean([a for a in late if a is not None])),
        "accuracy_last_10min": late,
        "runs_98pct_last_10min": s["runs_98pct_last_10min"],
        "runs_correct_above_incorrect": sum(r["correct_mean_final"] > r["incorrect_mean_final"] for r in s["runs"]),
        "auc": s["separation"]["auc"],
        "rare_corr_rate_mean": float(np.mean([r["rare_corr_rate_mean"] for r in s["runs"]])),
        "cumulative_errors_mean": cumulative_errors(results, minutes).mean(axis=0).round(3).tolist(),
        "wall_s": round(wall_s, 2),
    }


def run_sweep(factor: str, values: list[float], config: dict[str, Any], runs: int, minutes: float, seed: int,
              workers: int, show_progress: bool = True, scheduler: str | None = None,
              results_dir: Path | None = None, resume: bool = False) -> list[dict]:  # fmt: skip
    """One experiment per value, the same seeds for every value; all runs of all values are one
    set of jobs (rps_experiments.jobs), so a cluster is kept busy across values."""
    section, name = parse_factor(factor)
    configs = [with_values(config, [(section, name, value)]) for value in values]
    jobs = {f"value_{k:02d}_run_{i:03d}": dict(seed=seed + i, minutes=minutes, learner=cfg["learner"],
                                               protocol=cfg["protocol"], tutor=cfg["tutor"], fixed_thresholds=None)
            for k, cfg in enumerate(configs) for i in range(runs)}  # fmt: skip
    start = time.perf_counter()
    done = run_jobs(_run_one, jobs, workers=workers, scheduler=scheduler, results_dir=results_dir, resume=resume,
                    progress=show_progress, desc="runs")  # fmt: skip
    wall_per_value = (time.perf_counter() - start) / len(values)
    points = []
    for k, value in enumerate(values):
        results = [done[f"value_{k:02d}_run_{i:03d}"] for i in range(runs)]
        point = point_summary(value, results, minutes, wall_per_value)
        points.append(point)
        print(f"{factor} = {value:g}: errors {point['errors_mean']:.1f} ({point['errors_min']}-{point['errors_max']}), "
              f"last-10-min accuracy {point['accuracy_last_10min_mean']:.3f}, AUC {point['auc']:.3f}",
              file=sys.stderr, flush=True)  # fmt: skip
    return points


def plot_sweeps(sweeps: list[dict], out: Path) -> Path:
    """Cumulative errors per value (one panel per sweep), then errors and accuracy vs value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(sweeps) + 2, figsize=(4.2 * (len(sweeps) + 2), 3.6))
    for ax, sweep in zip(axes[: len(sweeps)], sweeps, strict=True):
        cmap = plt.get_cmap("viridis")
        for k, point in enumerate(sweep["points"]):
            curve = np.asarray(point["cumulative_errors_mean"])
            minutes = np.arange(1, len(curve) + 1) * CURVE_BIN_S / 60.0
            ax.plot(minutes, curve, color=cmap(k / max(1, len(sweep["points"]) - 1)), label=f"{point['value']:g}")
        ax.set_title(sweep["label"], fontsize=9)
        ax.set_xlabel("time (min)")
        ax.set_ylabel("cumulative errors (mean of runs)")
        ax.legend(title=sweep["factor"].split(".")[-1], fontsize=7, title_fontsize=7)
    ax_err, ax_acc = axes[-2], axes[-1]
    for sweep in sweeps:
        x = [p["value"] for p in sweep["points"]]
        err = np.array([[p["errors_mean"], p["errors_min"], p["errors_max"]] for p in sweep["points"]])
        ax_err.errorbar(x, err[:, 0], yerr=[err[:, 0] - err[:, 1], err[:, 2] - err[:, 0]], marker="o",
                        capsize=3, label=sweep["label"])  # fmt: skip
        ax_acc.plot(x, [p["accuracy_last_10min_mean"] for p in sweep["points"]], marker="o", label=sweep["label"])
    ax_err.set_xlabel(sweeps[0]["factor"])
    ax_err.set_ylabel(f"errors per run (mean, min-max; {sweeps[0]['minutes']:g} min)")
    ax_acc.set_xlabel(sweeps[0]["factor"])
    ax_acc.set_ylabel("accuracy, last 10 min (mean of runs)")
    ax_acc.axhline(0.9, color="grey", ls=":", lw=1)
    ax_acc.axhline(1 / 3, color="grey", ls="--", lw=1)
    ax_acc.set_ylim(0, 1.02)
    for ax in (ax_err, ax_acc):
        ax.legend(fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def build_parser() -> argparse.ArgumentParser:
    """Command-line options."""
    ap = cli.Parser(prog="rps-sweep", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--factor", help="section.name of the swept value, e.g. tutor.p_missing")
    ap.add_argument("--values", type=cli.number(), nargs="+", help="values of the factor")
    ap.add_argument("--set", dest="assignments", nargs="*", default=[], metavar="SECTION.NAME=VALUE",
                    help="values fixed for the whole sweep")  # fmt: skip
    ap.add_argument("--params", type=cli.existing, default=None, help="YAML with sections learner / protocol / tutor")
    ap.add_argument("--runs", type=cli.integer(1, MAX_RUNS), default=10, help="runs per value")
    ap.add_argument("--minutes", type=cli.number(0, MAX_MINUTES, lo_open=True), default=60.0,
                    help="simulated minutes per run")  # fmt: skip
    ap.add_argument("--seed", type=cli.integer(0, 2**31 - 1), default=0,
                    help="run i uses seed SEED + i, for every value")  # fmt: skip
    add_cluster_arguments(ap)
    ap.add_argument("--label", default=None, help="name of this sweep in figures (default: the --set values)")
    ap.add_argument("--out", type=cli.out_dir, required=True, help="output directory (or PNG file with --plot)")
    ap.add_argument("--plot", type=cli.existing, nargs="+", default=None, metavar="SWEEP_JSON",
                    help="only draw finished sweeps side by side into --out")  # fmt: skip
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rps-sweep``."""
    args = build_parser().parse_args(argv)
    if args.plot:
        try:
            sweeps = [json.loads(p.read_text()) for p in args.plot]
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            cli.fail("rps-sweep", f"cannot read a sweep: {exc}")
        print(plot_sweeps(sweeps, args.out))
        return 0
    if not args.factor or not args.values:
        cli.fail("rps-sweep", "--factor and --values are required (or --plot)")
    try:
        learner, protocol, tutor = load_config(args.params)
        config = {"learner": learner, "protocol": protocol, "tutor": tutor}
        parse_factor(args.factor)
        fixed = [parse_assignment(a) for a in args.assignments]
        config = with_values(config, fixed)
        for value in args.values:  # refuse a bad value before hours of runs
            with_values(config, [(*parse_factor(args.factor), value)])
    except (TypeError, ValueError) as exc:
        cli.fail("rps-sweep", str(exc))
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    points = run_sweep(args.factor, args.values, config, args.runs, args.minutes, args.seed, args.workers,
                       show_progress=not args.quiet, scheduler=args.scheduler, results_dir=args.out / RUNS_DIR,
                       resume=args.resume)  # fmt: skip
    sweep = {
        "factor": args.factor,
        "label": args.label or (", ".join(args.assignments) if args.assignments else "defaults"),
        "runs": args.runs,
        "minutes": args.minutes,
        "seed": args.seed,
        "fixed": args.assignments,
        "params": {k: v.to_dict() for k, v in config.items()},
        "points": points,
        "wall_s": round(time.perf_counter() - start, 1),
    }
    (args.out / "sweep.json").write_text(json.dumps(sweep, indent=2) + "\n")
    plot_sweeps([sweep], args.out / "sweep.png")
    print(f"{args.factor}: {len(points)} values x {args.runs} runs x {args.minutes:g} min in {sweep['wall_s']} s "
          f"-> {args.out}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
