"""``rps-calibrate``: an Optuna study over the values the paper leaves open.

The sampler is seeded TPE (``--sampler random`` for plain random search).  The study lives in
``--storage``, by default a SQLite file ``OUT/study.db``: ``--resume`` continues a stopped study
from it, and a PostgreSQL URL (with its driver installed) lets the workers of many machines
share one.  Configurations are asked in batches of ``--batch`` and their runs go to
rps_experiments.jobs (an embedded Dask cluster, or ``--scheduler``); a batch is told back in
trial order before the next is asked, so one seed and batch size give one study whatever the
number of workers.

Every configuration is run with the offline harness of ``rps-experiment`` on the same run seeds
(default 1000, 1001: the tuning seeds, never the ones results are reported on) and scored by its
mean errors (the objective, minimised).  The specified values of the paper are never touched:
only the names in the search space may vary, and the default space holds only chosen values
(DESIGN.md, "Not specified by the paper").  Configuration 0 is the current defaults, for
reference (run beside the study, not a trial of it); configuration k is trial k - 1.

Writes ``results.csv`` (one row a configuration: its values, errors and late accuracy per seed,
the correlation rate), ``best.yaml`` (the best configuration as an ``rps-experiment --params``
file) and prints the ten best.  A space file is YAML: ``section.name: [lo, hi]`` (uniform),
``[log, lo, hi]`` (log-uniform) or ``{choices: [...]}`` (repeated choices count once).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm import tqdm

from rps_common import cli
from rps_experiments.experiment import MAX_MINUTES, MAX_RUNS, add_cluster_arguments, config_or_fail
from rps_experiments.jobs import JobRunner
from rps_experiments.offline_session import run_session
from rps_experiments.sweep import SECTIONS, check_name, parse_factor, with_values

STUDY_FILE = "study.db"  # under --out: the default SQLite storage of the study
MAX_INVALID_PER_CONFIG = 100  # draws breaking a constraint between values, per configuration wanted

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

def distributions(space: dict[str, Any]) -> dict[str, Any]:
    """Optuna distributions of a space (``section.name`` -> spec)."""
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    out: dict[str, Any] = {}
    for name, spec in space.items():
        if isinstance(spec, dict):
            out[name] = CategoricalDistribution(list(dict.fromkeys(spec["choices"])))
        elif spec[0] == "log":
            out[name] = FloatDistribution(float(spec[1]), float(spec[2]), log=True)
        else:
            out[name] = FloatDistribution(float(spec[0]), float(spec[1]))
    return out


def apply(config: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    """The base config with ``values`` (``section.name`` -> value) set and validated."""
    return with_values(config, [(*parse_factor(name), value) for name, value in values.items()])


def _evaluate(job: dict[str, Any]) -> dict[str, Any]:
    """One configuration on one seed: errors, late accuracy, correlation rate (NaN if refused)."""
    cfg, minutes, seed = apply(job["base"], job["values"]), job["minutes"], job["seed"]
    try:
        res = run_session(seed, minutes, cfg["learner"], cfg["protocol"], cfg["tutor"], snapshot_every=minutes * 60.0)
    except (ValueError, FloatingPointError) as exc:  # a configuration the model refuses
        return {"errors": math.nan, "late": math.nan, "rate": math.nan, "failed": str(exc)[:80]}
    late = res.accuracy_since(max(0.0, minutes * 60.0 - job["late_window"]))
    return {"errors": float(res.errors), "late": float(late if late is not None else math.nan),
            "rate": float(res.rates[:, 0].mean()), "failed": ""}  # fmt: skip


def make_sampler(kind: str, seed: int, trials_before: int) -> Any:
    """The seeded sampler; a resumed study draws on from seed + trials already in it, so that its
    new trials are not the first ones again."""
    import optuna

    seed = seed + trials_before
    if kind == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed)


def open_study(storage: str, name: str, sampler: str, sampler_seed: int, resume: bool) -> Any:
    """Create the study, or with ``resume`` load it; trials a stopped run left running are failed."""
    import optuna
    from optuna.trial import TrialState

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    exists = name in optuna.get_all_study_names(storage) if _storage_exists(storage) else False
    if exists and not resume:
        raise ValueError(f"study {name!r} is already in {storage}: --resume continues it")
    study = optuna.create_study(study_name=name, storage=storage, direction="minimize", load_if_exists=True)
    study.sampler = make_sampler(sampler, sampler_seed, len(study.trials))
    for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(trial.number, state=TrialState.FAIL)  # interrupted: its configuration is not counted
    return study


def _storage_exists(storage: str) -> bool:
    if storage.startswith("sqlite:///"):
        return Path(storage.removeprefix("sqlite:///")).exists()
    return True


def search(base: dict[str, Any], space: dict[str, Any], n_configs: int, seeds: list[int], minutes: float,
           late_window: float, study: Any, runner: JobRunner, batch: int,
           progress: bool = True) -> list[dict[str, Any]]:  # fmt: skip
    """Run the study to ``n_configs`` finished trials (plus the defaults) and return one row per
    configuration, best first."""
    from optuna.trial import TrialState

    apply(base, {})
    for name in space:  # an unknown name is refused at once, not redrawn
        check_name(base, *parse_factor(name))
    dists = distributions(space)
    job = dict(base=base, minutes=minutes, late_window=late_window)
    defaults = runner.run(_evaluate, {f"defaults_seed_{s}": {**job, "values": {}, "seed": s} for s in seeds},
                          progress=False)  # fmt: skip
    finished = lambda: [t for t in study.get_trials(deepcopy=False) if "per_seed" in t.user_attrs]  # noqa: E731
    n_done = min(n_configs, len(finished()))
    bar = tqdm(total=n_configs, initial=n_done, unit="config", file=sys.stderr, disable=not progress)
    invalid = 0
    while n_done < n_configs:
        trials = []
        for _ in range(min(batch, n_configs - n_done)):
            trial = study.ask(dists)
            try:
                apply(base, trial.params)
            except ValueError as exc:  # a constraint between values: told as failed, drawn again
                invalid += 1
                trial.set_user_attr("failed", f"invalid: {exc}"[:120])
                study.tell(trial, state=TrialState.FAIL)
                if invalid > MAX_INVALID_PER_CONFIG * (n_configs + 1):
                    raise ValueError("the search space hardly ever gives a valid configuration") from None
                continue
            trials.append(trial)
        jobs = {f"trial_{t.number}_seed_{s}": {**job, "values": t.params, "seed": s} for t in trials for s in seeds}
        results = runner.run(_evaluate, jobs, progress=False)
        for trial in trials:
            per = [results[f"trial_{trial.number}_seed_{s}"] for s in seeds]
            trial.set_user_attr("per_seed", per)
            errors = [p["errors"] for p in per]
            if any(math.isnan(e) for e in errors):
                study.tell(trial, state=TrialState.FAIL)
            else:
                study.tell(trial, float(np.mean(errors)))
            n_done += 1
            bar.update()
    bar.close()
    rows = [_row(0, {}, [defaults[f"defaults_seed_{s}"] for s in seeds], space)]
    rows += [_row(t.number + 1, t.params, t.user_attrs["per_seed"], space) for t in finished()]
    rows.sort(key=lambda r: (math.isnan(r["errors_mean"]), r["errors_mean"], -r["late_mean"]))
    return rows


def _row(config: int, values: dict[str, Any], per: list[dict[str, Any]], space: dict[str, Any]) -> dict[str, Any]:
    errors = [p["errors"] for p in per]
    return {"config": config, **{k: values.get(k, "default") for k in space},
            "errors_mean": float(np.mean(errors)), "errors_max": float(np.max(errors)),
            "late_mean": float(np.mean([p["late"] for p in per])),
            "rate_mean": float(np.mean([p["rate"] for p in per])),
            "errors": " ".join(f"{e:g}" for e in errors),
            "failed": "; ".join(p["failed"] for p in per if p["failed"])}  # fmt: skip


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
    ap.add_argument("--sampler", choices=("tpe", "random"), default="tpe", help="Optuna sampler")
    ap.add_argument("--sampler-seed", type=seed, default=0, help="seed of the sampler")
    ap.add_argument("--batch", type=cli.integer(1, 1024), default=8,
                    help="configurations asked at a time (with the seed, it fixes the study)")  # fmt: skip
    ap.add_argument("--storage", default=None, help="Optuna storage URL (default sqlite:///OUT/study.db)")
    ap.add_argument("--study-name", default="rps-calibrate", help="name of the study in the storage")
    ap.add_argument("--space", type=cli.existing, default=None, help="YAML search space (default: the built-in one)")
    ap.add_argument("--params", type=cli.existing, default=None,
                    help="base configuration (rps-experiment --params YAML)")  # fmt: skip
    add_cluster_arguments(ap)
    ap.add_argument("--out", type=cli.out_dir, required=True, help="output directory")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rps-calibrate``."""
    args = build_parser().parse_args(argv)
    learner, protocol, tutor = config_or_fail(args.params, "rps-calibrate")
    base = {"learner": learner, "protocol": protocol, "tutor": tutor}
    space = DEFAULT_SPACE
    if args.space is not None:
        try:
            space = yaml.safe_load(args.space.read_text()) or {}
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
            cli.fail("rps-calibrate", f"cannot read the space {args.space}: {exc}")
    args.out.mkdir(parents=True, exist_ok=True)
    storage = args.storage or f"sqlite:///{(args.out / STUDY_FILE).resolve()}"
    try:
        study = open_study(storage, args.study_name, args.sampler, args.sampler_seed, args.resume)
        with JobRunner(args.workers, args.scheduler) as runner:
            rows = search(base, space, args.configs, args.seeds, args.minutes, args.late_window, study, runner,
                          args.batch, progress=not args.quiet)  # fmt: skip
    except (TypeError, ValueError, KeyError) as exc:  # KeyError: a malformed space entry
        cli.fail("rps-calibrate", str(exc))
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
    print(f"-> {args.out}/results.csv, {args.out}/best.yaml; study {args.study_name!r} in {storage}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
