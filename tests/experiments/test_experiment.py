"""The offline session and rps-experiment: protocol, determinism, learning, files (no ROS)."""

import csv
import json

import numpy as np
import pytest
from rps_experiments.offline_session import TRIAL_COLUMNS, run_session
from rps_tutor_sim.tutor_policy import TutorPolicy

from rps_common import rules
from rps_experiments import experiment


def test_offline_session_protocol_and_determinism():
    a = run_session(7, 3.0)
    b = run_session(7, 3.0)
    assert a.trials == b.trials
    assert np.array_equal(a.modulation, b.modulation)
    assert 15 <= len(a.trials) <= 30  # one trial every 6-12 s for 180 s
    gaps = np.diff([t["t_go"] for t in a.trials])
    assert gaps.min() >= 6.0 - 1e-9 and gaps.max() <= 12.0 + 0.2
    for t in a.trials:
        assert set(TRIAL_COLUMNS) == set(t)
        assert t["correct"] == (t["answer"] == t["correct_answer"])
        assert t["correct_answer"] == ["i_win", "you_win", "no_one_wins"][rules.correct_action(t["stimulus"])]
        assert (t["reward"] > 0) == t["correct"] and 0.0 <= t["delay"] <= 5.0
    # a reward lifts m (positive), a punishment lowers it: m follows the feedback signs
    assert a.modulation.max() > 0.1 and a.modulation.min() < -0.1
    assert len(a.modulation) == 900 and a.pathway_snapshots.shape == (4, 9, 3)
    c = run_session(8, 3.0)
    assert c.trials != a.trials


def test_no_feedback_means_no_modulation_and_no_learning():
    res = run_session(3, 2.0, tutor=TutorPolicy(p_missing=1.0))
    assert np.all(res.modulation == 0.0)
    assert np.all(res.pathway_snapshots[-1] == 0.0)


def test_learning_beats_chance_on_a_short_run():
    res = run_session(21, 15.0)
    late = res.accuracy_since(600.0)
    assert late is not None and late > 0.6  # chance is 1/3
    pw, mask = res.pathway_snapshots[-1], rules.correct_mask()
    assert pw[mask].mean() > 2 * pw[~mask].mean()


def test_experiment_command_writes_summary_csv_and_figures(tmp_path, capsys):
    params = tmp_path / "p.yaml"
    params.write_text("learner:\n  gamma: 0.5\ntutor:\n  delay_max: 4.0\n")
    out = tmp_path / "exp"
    rc = experiment.main(["--runs", "2", "--minutes", "2", "--seed", "5", "--workers", "2", "--out", str(out),
                          "--params", str(params), "--p-wrong", "0.1", "--quiet"])  # fmt: skip
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [r["seed"] for r in summary["runs"]] == [5, 6]
    run = summary["runs"][0]
    for key in ("errors", "trials", "last_error_trial", "accuracy_last_10min", "pathways_final",
                "correct_mean_final", "incorrect_mean_final", "rare_corr_rate_mean",
                "rare_decorr_rate_mean"):  # fmt: skip
        assert key in run
    assert np.array(run["pathways_final"]).shape == (9, 3)
    assert summary["errors_min"] <= summary["errors_mean"] <= summary["errors_max"]
    assert summary["params"]["tutor"]["delay_max"] == 4.0 and summary["params"]["tutor"]["p_wrong"] == 0.1
    assert summary["params"]["learner"]["n_neurons"] == 800
    rows = list(csv.DictReader(open(out / "runs" / "run_00_trials.csv")))
    assert len(rows) == run["trials"]
    assert sum(r["correct"] == "False" for r in rows) == run["errors"]
    for name in ("fig6a_pathways.png", "fig6b_modulation.png", "errors.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "errors: mean" in capsys.readouterr().out
    # same seeds, one worker: identical results (parallelism does not change a run)
    out2 = tmp_path / "exp2"
    experiment.main(["--runs", "2", "--minutes", "2", "--seed", "5", "--workers", "1", "--out", str(out2),
                     "--params", str(params), "--p-wrong", "0.1", "--quiet", "--no-plots"])  # fmt: skip
    again = json.loads((out2 / "summary.json").read_text())
    assert [r["errors"] for r in again["runs"]] == [r["errors"] for r in summary["runs"]]
    assert again["runs"][1]["pathways_final"] == summary["runs"][1]["pathways_final"]


def test_experiment_refuses_bad_params_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    for text, says in [("learner:\n  p_connect: 3\n", "p_connect"), ("nonsense: 1\n", "unknown section"),
                       ("learner: [1, 2]\n", "bad.yaml"), ("\x00\xff", "bad.yaml")]:  # fmt: skip
        bad.write_text(text)
        with pytest.raises(SystemExit) as exit_:
            experiment.main(["--params", str(bad), "--out", str(tmp_path / "x")])
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and says in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "x").exists()  # refused before anything is written


def test_experiment_runs_another_rule_and_refuses_thresholds_it_has_not(tmp_path, capsys):
    out = tmp_path / "td"
    assert experiment.main(["--runs", "2", "--minutes", "3", "--rule", "td", "--workers", "1", "--out", str(out),
                            "--quiet", "--no-plots"]) == 0  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert summary["params"]["learner"]["rule"] == "td"
    assert summary["runs"][0]["rare_corr_rate_mean"] == 0.0  # no network, no rare events
    assert np.array(summary["runs"][0]["pathways_final"]).shape == (9, 3)  # td's values
    with pytest.raises(SystemExit) as exc:
        experiment.main(["--rule", "eh", "--fixed-thresholds", "0.1", "-0.1", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2 and "rule 'eh' has none" in capsys.readouterr().err
