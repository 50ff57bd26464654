"""The experiments on Dask distributed as its users run it: a scheduler and workers started with
the ``dask`` command in processes of their own; and the Optuna calibration study stopped and
resumed from its SQLite file."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent
SWEEP = ["--factor", "tutor.p_missing", "--values", "0", "0.5", "--runs", "3", "--minutes", "4", "--seed", "7",
         "--quiet"]  # fmt: skip


@contextmanager
def dask_cluster(tmp_path: Path, n_workers: int = 2):
    """``dask scheduler`` and ``n_workers`` single-threaded ``dask worker`` processes (each in a
    session of its own, so that a test can kill one with its nanny); yields (address, workers)."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--port", "0", "--no-dashboard", "--scheduler-file",
                               str(file)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)]  # fmt: skip
    try:
        end = time.monotonic() + 60
        while not file.exists() and time.monotonic() < end:
            time.sleep(0.2)
        assert file.exists(), "the dask scheduler did not start"
        address = json.loads(file.read_text())["address"]
        workers = [subprocess.Popen([str(BIN / "dask"), "worker", address, "--nthreads", "1", "--no-dashboard"],
                                    env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    start_new_session=True) for _ in range(n_workers)]  # fmt: skip
        procs += workers
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(n_workers, timeout=60)
        yield address, workers
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


def points(out: Path) -> list[dict]:
    sweep = json.loads((out / "sweep.json").read_text())
    return [{k: v for k, v in p.items() if k != "wall_s"} for p in sweep["points"]]


@pytest.fixture(scope="module")
def embedded_sweep(tmp_path_factory) -> list[dict]:
    from rps_experiments import sweep

    out = tmp_path_factory.mktemp("embedded")
    assert sweep.main([*SWEEP, "--workers", "2", "--out", str(out)]) == 0
    assert len(list((out / "jobs").glob("*.pkl"))) == 6  # every run kept as it finished
    return points(out)


def test_a_sweep_on_a_running_scheduler_equals_the_embedded_run(tmp_path, embedded_sweep):
    from rps_experiments import experiment, sweep

    with dask_cluster(tmp_path) as (address, _):
        assert sweep.main([*SWEEP, "--scheduler", address, "--out", str(tmp_path / "remote")]) == 0
        assert points(tmp_path / "remote") == embedded_sweep
        args = ["--runs", "3", "--minutes", "2", "--seed", "4", "--no-plots", "--quiet"]
        assert experiment.main([*args, "--scheduler", address, "--out", str(tmp_path / "e_remote")]) == 0
    assert experiment.main([*args, "--workers", "1", "--out", str(tmp_path / "e_local")]) == 0
    summaries = [json.loads((tmp_path / d / "summary.json").read_text()) for d in ("e_remote", "e_local")]
    for s in summaries:
        s.pop("wall_s")
    assert summaries[0] == summaries[1]


def test_a_worker_killed_mid_sweep_has_its_job_run_again_and_nothing_lost(tmp_path, embedded_sweep):
    out = tmp_path / "killed"
    with dask_cluster(tmp_path) as (address, workers):
        sweep = subprocess.Popen([str(BIN / "rps-sweep"), *SWEEP, "--scheduler", address, "--out", str(out)],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)  # fmt: skip
        end = time.monotonic() + 120
        while not list((out / "jobs").glob("*.pkl")) and time.monotonic() < end and sweep.poll() is None:
            time.sleep(0.05)
        assert list((out / "jobs").glob("*.pkl")), "no job finished"
        os.killpg(workers[0].pid, signal.SIGKILL)  # the worker and its nanny, mid-job
        printed = sweep.communicate(timeout=300)[0]
        assert sweep.returncode == 0, printed[-2000:]
    assert len(list((out / "jobs").glob("*.pkl"))) == 6
    assert points(out) == embedded_sweep


def test_a_resumed_sweep_runs_only_the_missing_jobs(tmp_path, embedded_sweep):
    from rps_experiments import sweep

    out = tmp_path / "resumed"
    assert sweep.main([*SWEEP, "--workers", "1", "--out", str(out)]) == 0
    kept = sorted((out / "jobs").glob("*.pkl"))
    kept[0].unlink()
    stamps = {p.name: p.stat().st_mtime_ns for p in kept[1:]}
    assert sweep.main([*SWEEP, "--workers", "1", "--resume", "--out", str(out)]) == 0
    assert {p.name: p.stat().st_mtime_ns for p in kept[1:]} == stamps  # not run again
    assert kept[0].exists() and points(out) == embedded_sweep


CALIBRATE = ["--minutes", "1", "--seeds", "3", "--workers", "1", "--batch", "2", "--quiet"]


def trials(out: Path) -> list[dict]:
    import optuna

    study = optuna.load_study(study_name="rps-calibrate", storage=f"sqlite:///{out / 'study.db'}")
    return [{"number": t.number, "state": t.state.name, "params": t.params} for t in study.trials]


def test_a_calibration_study_is_stopped_and_resumed_from_its_sqlite_file(tmp_path, capsys):
    import optuna

    from rps_experiments import calibrate

    space = tmp_path / "space.yaml"
    space.write_text("learner.w_inh: [log, 0.05, 0.5]\nlearner.gamma: [0.2, 0.5]\n")
    out = tmp_path / "cal"
    assert calibrate.main([*CALIBRATE, "--configs", "2", "--space", str(space), "--out", str(out)]) == 0
    first = trials(out)
    assert [t["state"] for t in first] == ["COMPLETE", "COMPLETE"]
    # a run stopped mid-batch leaves a trial running in the file
    study = optuna.load_study(study_name="rps-calibrate", storage=f"sqlite:///{out / 'study.db'}")
    study.ask()
    with pytest.raises(SystemExit) as exit_:  # the same --out without --resume would mix two studies
        calibrate.main([*CALIBRATE, "--configs", "4", "--space", str(space), "--out", str(out)])
    assert exit_.value.code == 2 and "--resume" in capsys.readouterr().err
    assert calibrate.main([*CALIBRATE, "--configs", "4", "--resume", "--space", str(space), "--out", str(out)]) == 0
    resumed = trials(out)
    assert resumed[:2] == first
    assert resumed[2]["state"] == "FAIL"  # the interrupted trial
    complete = [t for t in resumed if t["state"] == "COMPLETE"]
    assert len(complete) == 4
    assert len({json.dumps(t["params"], sort_keys=True) for t in complete}) == 4  # new draws, not the first again
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert sorted(int(r["config"]) for r in rows) == [0] + [t["number"] + 1 for t in complete]
