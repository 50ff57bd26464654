"""rps-sweep: one experiment per value on the same seeds, the summary it keeps, bad input."""

import json

import numpy as np
import pytest
from rps_common.protocol import TrialProtocol
from rps_learner.params import LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy

from rps_experiments import sweep


def test_sweep_writes_points_on_the_same_seeds(tmp_path):
    out = tmp_path / "sw"
    rc = sweep.main(["--factor", "tutor.p_wrong", "--values", "0", "1", "--set", "tutor.delay_max=1",
                     "--runs", "2", "--minutes", "3", "--workers", "1", "--seed", "5", "--quiet", "--out", str(out)])
    assert rc == 0
    data = json.loads((out / "sweep.json").read_text())
    assert (out / "sweep.png").stat().st_size > 10_000
    assert data["params"]["tutor"]["delay_max"] == 1.0 and data["seed"] == 5
    honest, liar = data["points"]
    assert [honest["value"], liar["value"]] == [0.0, 1.0]
    for point in (honest, liar):
        curve = np.array(point["cumulative_errors_mean"])
        assert len(curve) == 3 and np.all(np.diff(curve) >= 0)
        assert curve[-1] == pytest.approx(point["errors_mean"])  # every error falls in some bin
        assert len(point["errors"]) == 2
    # a tutor who always lies rewards the wrong answers: correct pathways cannot win
    assert liar["auc"] < honest["auc"]
    fig = tmp_path / "both.png"
    assert sweep.main(["--plot", str(out / "sweep.json"), str(out / "sweep.json"), "--out", str(fig)]) == 0
    assert fig.stat().st_size > 10_000


def test_bad_factor_or_value_is_refused_before_running(tmp_path, capsys):
    p_missing = ["--factor", "tutor.p_missing", "--values", "0"]
    for args, says in [(["--factor", "p_missing", "--values", "0"], "section.name"),
                       (["--factor", "tutor.colour", "--values", "0"], "no value 'colour'"),
                       ([*p_missing, "1.5"], "p_missing"),
                       ([*p_missing, "--set", "learner.mu=low"], "not a number")]:  # fmt: skip
        with pytest.raises(SystemExit) as exit_:
            sweep.main([*args, "--out", str(tmp_path)])
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and says in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "sweep.json").exists()


def test_with_values_keeps_types_and_leaves_the_input_alone():
    config = {"learner": LearnerParams(), "protocol": TrialProtocol(), "tutor": TutorPolicy()}
    changed = sweep.with_values(config, [("learner", "group_size", 40.0), ("tutor", "p_missing", 0.2)])
    assert changed["learner"].group_size == 40 and isinstance(changed["learner"].group_size, int)
    assert changed["tutor"].p_missing == 0.2 and config["tutor"].p_missing == 0.0


def test_calibrate_ranks_the_defaults_and_random_configs_and_writes_a_usable_params_file(tmp_path):
    import csv

    from rps_experiments.experiment import load_config

    from rps_experiments import calibrate

    space = tmp_path / "space.yaml"
    space.write_text("learner.w_inh: [log, 0.05, 0.5]\nprotocol.input_duration: {choices: [1.0, 2.0]}\n")
    out = tmp_path / "cal"
    assert calibrate.main(["--configs", "3", "--minutes", "2", "--seeds", "3", "--workers", "1",
                           "--space", str(space), "--out", str(out)]) == 0  # fmt: skip
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert sorted(int(r["config"]) for r in rows) == [0, 1, 2, 3]
    assert [float(r["errors_mean"]) for r in rows] == sorted(float(r["errors_mean"]) for r in rows)
    defaults = next(r for r in rows if r["config"] == "0")
    assert defaults["learner.w_inh"] == "default"
    assert all(0.05 <= float(r["learner.w_inh"]) <= 0.5 for r in rows if r["config"] != "0")
    learner, protocol, _ = load_config(str(out / "best.yaml"))  # the winner runs as it was scored
    best = rows[0]
    if best["config"] != "0":
        assert learner.w_inh == pytest.approx(float(best["learner.w_inh"]))
        assert protocol.input_duration == float(best["protocol.input_duration"])


def test_calibrate_refuses_a_space_that_touches_unknown_values(tmp_path, capsys):
    from rps_experiments import calibrate

    space = tmp_path / "space.yaml"
    space.write_text("learner.colour: [0, 1]\n")
    with pytest.raises(SystemExit) as exit_:
        calibrate.main(["--configs", "1", "--space", str(space), "--out", str(tmp_path / "o")])
    assert exit_.value.code == 2 and "colour" in capsys.readouterr().err
