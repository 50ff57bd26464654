"""``rps-calibrate``: seeded random search over the values the paper leaves open.

Every configuration is run with the offline harness of ``rps-experiment`` on the same run seeds
(default 1000, 1001: the tuning seeds, never the ones results are reported on) and scored by
its errors.  The specified values of the paper are never touched: only the names in the search
space may vary, and the default space holds only chosen values (DESIGN.md, "Not specified by
the paper").  Configuration 0 is the current defaults, for reference.

Writes ``results.csv`` (one row a configuration: its values, errors and late accuracy per seed,
the correlation rate), ``best.yaml`` (the best configuration as an ``rps-experiment --params``
file) and prints the ten best.  A space file is YAML: ``section.name: [lo, hi]`` (uniform),
``[log, lo, hi]`` (log-uniform) or ``{choices: [...]}``.
"""

from __future__ import annotations

import argparse
import csv
import math
import multiprocessing as mp
import os
import sys
from typing import Any

import numpy as np
import yaml
from tqdm import tqdm

from rps_common import cli
from rps_experiments.experiment import MAX_MINUTES, MAX_RUNS, _warm_up, load_config
from rps_experiments.offline_session import run_session
from rps_experiments.sweep import SECTIONS, check_name, parse_factor, with_values

# the open values and where they were worth looking (wider than the sweeps of docs/calibration.md)
DEFAULT_SPACE: dict[str, Any] = {
    "learner.gamma": ["log", 0.25, 4.0],
    "learner.lambda_": ["log", 0.1, 4.0],
    "learner.m_clip": ["log", 0.25, 4.0],
    "learner.b": {"choices": [0.0, 0.0, -0.002, -0.005, 0.002]},
    "learner.w_exc_init": {"choices": [0.0, 0.0, 0.02, 0.05, 0.1, 0.2]},
    "learner.w_exc_init_spread": {"choices": [0.0, 0.0, 0.02, 0.05]},
    "learner.w_inh": ["log", 0.02, 1.5],
    "learner.w_to_inh": ["log", 0.05, 2.0],
    "learner.w_inh_to_inh": {"choices": [0.0, 0.0, 0.02, 0.05, 0.1, 0.3]},
    "learner.plastic_from_inhibitory": {"choices": [False, True]},
    "learner.groups_disjoint": {"choices": [True, True, False]},
    "learner.trace_clip": ["log", 0.3, 3.0],
    "protocol.input_duration": [0.6, 3.0],
    "protocol.readout_window": {"choices": [0.2, 0.4, 0.6, 1.0]},
    "protocol.feedback_duration": [0.6, 3.0],
}

_job_config: dict[str, Any] = {}


def sample(space: dict[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    """One configuration drawn from ``space``."""
    out = {}
    for name, spec in space.items():
        if isinstance(spec, dict):
            choices = spec["choices"]
            out[name] = choices[int(rng.integers(len(choices)))]
        elif spec[0] == "log":
            out[name] = float(math.exp(rng.uniform(math.log(spec[1]), math.log(spec[2]))))
        else:
            out[name] = float(rng.uniform(spec[0], spec[1]))
    return out


def apply(config: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    """The base config with ``values`` (``section.name`` -> value) set and validated."""
    return with_values(config, [(*parse_factor(name), value) for name, value in values.items()])


def _evaluate(job: tuple[int, int, dict[str, Any]]) -> tuple[int, int, dict[str, float]]:
    index, seed, values = job
    cfg = apply(_job_config["base"], values)
    minutes = _job_config["minutes"]
    try:
        res = run_session(seed, minutes, cfg["learner"], cfg["protocol"], cfg["tutor"], snapshot_every=minutes * 60.0)
    except (ValueError, FloatingPointError) as exc:  # a configuration the model refuses
        return index, seed, {"errors": math.nan, "late": math.nan, "rate": math.nan, "failed": str(exc)[:80]}
    late = res.accuracy_since(max(0.0, minutes * 60.0 - _job_config["late_window"]))
    return index, seed, {"errors": float(res.errors), "late": float(late if late is not None else math.nan),
                         "rate": float(res.rates[:, 0].mean()), "failed": ""}  # fmt: skip


def search(base: dict[str, Any], space: dict[str, Any], n_configs: int, seeds: list[int], minutes: float,
           sampler_seed: int, workers: int, late_window: float) -> list[dict[str, Any]]:  # fmt: skip
    """Evaluate the defaults and ``n_configs`` random configurations on every seed."""
    rng = np.random.Generator(np.random.PCG64(sampler_seed))
    apply(base, {})
    for name in space:  # an unknown name is refused at once, not redrawn
        check_name(base, *parse_factor(name))
    configs: list[dict[str, Any]] = [{}]
    tries = 0
    while len(configs) <= n_configs:  # draws that break a constraint between values are drawn again
        values = sample(space, rng)
        tries += 1
        try:
            apply(base, values)
        except ValueError:
            if tries > 100 * (n_configs + 1):
                raise ValueError("the search space hardly ever gives a valid configuration") from None
            continue
        configs.append(values)
    _job_config.update(base=base, minutes=minutes, late_window=late_window)
    jobs = [(i, s, values) for i, values in enumerate(configs) for s in seeds]
    _warm_up(base["learner"])
    results: dict[int, dict[int, dict[str, float]]] = {i: {} for i in range(len(configs))}
    bar = tqdm(total=len(jobs), unit="run", file=sys.stderr)
    if workers <= 1:
        for job in jobs:
            i, s, r = _evaluate(job)
            results[i][s] = r
            bar.update()
    else:
        with mp.get_context("fork").Pool(workers) as pool:
            for i, s, r in pool.imap_unordered(_evaluate, jobs):
                results[i][s] = r
                bar.update()
    bar.close()
    rows = []
    for i, values in enumerate(configs):
        per = [results[i][s] for s in seeds]
        errors = [p["errors"] for p in per]
        row = {"config": i, **{k: values.get(k, "default") for k in space},
               "errors_mean": float(np.mean(errors)), "errors_max": float(np.max(errors)),
               "late_mean": float(np.mean([p["late"] for p in per])),
               "rate_mean": float(np.mean([p["rate"] for p in per])),
               "errors": " ".join(f"{e:g}" for e in errors),
               "failed": "; ".join(p["failed"] for p in per if p["failed"])}  # fmt: skip
        rows.append(row)
    rows.sort(key=lambda r: (math.isnan(r["errors_mean"]), r["errors_mean"], -r["late_mean"]))
    return rows


def best_params_file(base: dict[str, Any], row: dict[str, Any], space: dict[str, Any]) -> dict[str, Any]:
    """The winning configuration as an ``rps-experiment --params`` mapping (only what it changes)."""
    out: dict[str, dict[str, Any]] = {s: {} for s in SECTIONS}
    for name in space:
        if row[name] != "default":
            section, field = parse_factor(name)
            value = row[name]
            out[section][field] = value.item() if hasattr(value, "item") else value
    return {k: v for k, v in out.items() if v}


def build_parser() -> argparse.ArgumentParser:
    """Command-line options."""
    ap = cli.Parser(prog="rps-calibrate", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    seed = cli.integer(0, 2**31 - 1)
    ap.add_argument("--configs", type=cli.integer(0, MAX_RUNS), default=200,
                    help="random configurations (besides the defaults)")  # fmt: skip
    ap.add_argument("--seeds", type=seed, nargs="+", default=[1000, 1001], help="run seeds, the same for every config")
    ap.add_argument("--minutes", type=cli.number(0, MAX_MINUTES, lo_open=True), default=20.0,
                    help="simulated minutes per run")  # fmt: skip
    ap.add_argument("--late-window", type=cli.number(0, 60 * MAX_MINUTES, lo_open=True), default=300.0,
                    help="s at the end over which late accuracy is taken")  # fmt: skip
    ap.add_argument("--sampler-seed", type=seed, default=0, help="seed of the random search itself")
    ap.add_argument("--space", type=cli.existing, default=None, help="YAML search space (default: the built-in one)")
    ap.add_argument("--params", type=cli.existing, default=None,
                    help="base configuration (rps-experiment --params YAML)")  # fmt: skip
    ap.add_argument("--workers", type=cli.integer(1, 1024), default=os.cpu_count() or 1, help="parallel processes")
    ap.add_argument("--out", type=cli.out_dir, required=True, help="output directory")
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rps-calibrate``."""
    args = build_parser().parse_args(argv)
    try:
        learner, protocol, tutor = load_config(args.params)
    except ValueError as exc:
        cli.fail("rps-calibrate", str(exc))
    base = {"learner": learner, "protocol": protocol, "tutor": tutor}
    space = DEFAULT_SPACE
    if args.space is not None:
        try:
            space = yaml.safe_load(args.space.read_text()) or {}
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
            cli.fail("rps-calibrate", f"cannot read the space {args.space}: {exc}")
    try:
        rows = search(base, space, args.configs, args.seeds, args.minutes, args.sampler_seed, args.workers,
                      args.late_window)  # fmt: skip
    except (TypeError, ValueError, KeyError) as exc:  # KeyError: a malformed space entry
        cli.fail("rps-calibrate", str(exc))
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (args.out / "best.yaml").write_text(yaml.safe_dump(best_params_file(base, rows[0], space), sort_keys=True))
    ref = next(r for r in rows if r["config"] == 0)
    print(f"defaults: errors {ref['errors_mean']:.1f} (max {ref['errors_max']:g}), "
          f"late accuracy {ref['late_mean']:.3f}")  # fmt: skip
    for r in rows[:10]:
        changed = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items() if k in space}
        print(f"#{r['config']:>4}: errors {r['errors_mean']:.1f} ({r['errors']}), late {r['late_mean']:.3f}, "
              f"rate {r['rate_mean']:.2f} %/s  {changed}")  # fmt: skip
    print(f"-> {args.out}/results.csv, {args.out}/best.yaml")
    return 0


if __name__ == "__main__":
    sys.exit(main())
