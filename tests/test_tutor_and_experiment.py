"""Tutor policy, the offline session protocol and the rps-experiment command."""

import csv
import json
from dataclasses import replace

import numpy as np
import pytest
from rps_common.protocol import TrialProtocol
from rps_experiments.offline_session import TRIAL_COLUMNS, run_session
from rps_tutor_sim.tutor_policy import TutorPolicy, decide_feedback

from rps_common import rules
from rps_experiments import experiment


def test_feedback_sign_delay_missing_and_wrong():
    rng = np.random.default_rng(0)
    policy = TutorPolicy(delay_min=1.0, delay_max=3.0, habituation_tau=0.0)
    fbs = [decide_feedback(policy, True, 0.0, rng) for _ in range(200)]
    assert all(f.given and f.reward == 1.0 and 1.0 <= f.delay <= 3.0 for f in fbs)
    assert decide_feedback(policy, False, 0.0, rng).reward == -1.0
    never = replace(policy, p_missing=1.0)
    assert all(not decide_feedback(never, True, 0.0, rng).given for _ in range(50))
    liar = replace(policy, p_wrong=1.0)
    assert all(decide_feedback(liar, True, 0.0, rng).reward == -1.0 for _ in range(50))


def test_habituation_and_intensity_spread():
    rng = np.random.default_rng(1)
    policy = TutorPolicy(habituation_tau=3600.0, intensity_spread=0.5)
    rewards = [decide_feedback(policy, True, 0.0, rng).reward for _ in range(300)]
    assert 0.5 <= min(rewards) < 0.6 and 1.4 < max(rewards) <= 1.5
    assert TutorPolicy(habituation_tau=3600.0).habituation(3600.0) == pytest.approx(np.exp(-1))


def test_policy_and_protocol_refuse_bad_values_by_name():
    with pytest.raises(ValueError, match="p_wrong"):
        TutorPolicy.from_mapping({"p_wrong": 1.5})
    with pytest.raises(ValueError, match="unknown tutor parameter.*colour"):
        TutorPolicy.from_mapping({"colour": 1})
    with pytest.raises(ValueError, match="interval_min"):
        TrialProtocol.from_mapping({"interval_min": 0})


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


def test_experiment_refuses_bad_params_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("learner:\n  p_connect: 3\n")
    with pytest.raises(SystemExit, match="p_connect"):
        experiment.main(["--params", str(bad), "--out", str(tmp_path / "x")])
    bad.write_text("nonsense: 1\n")
    with pytest.raises(SystemExit, match="unknown section"):
        experiment.main(["--params", str(bad), "--out", str(tmp_path / "x")])


def test_tutor_renders_while_the_robot_counts_and_holds_the_hand_up_until_seen():
    from rps_tutor_sim.tutor_core import SimulatedTutor, TutorTiming

    tutor = SimulatedTutor(seed=3, timing=TutorTiming(show_duration=1.5, min_show_frames=5))
    counted = SimulatedTutor(seed=3, timing=TutorTiming(show_duration=1.5, min_show_frames=5))
    for word, t in (("one", 0.0), ("two", 0.5), ("three", 1.0)):
        counted.hear(word, t)
    assert counted._next is not None  # picked and rendered during the count
    tutor.hear("go", 1.5)  # no count heard: made at "go", the same draws in the same order
    counted.hear("go", 1.5)
    assert tutor.move == counted.move and np.array_equal(tutor.hand_frame, counted.hand_frame)
    assert counted._next is None
    hand, empty = counted.hand_frame, counted.empty_frame
    assert not np.array_equal(hand, empty)
    # within show_duration the hand is shown; after it, until 5 frames of it were taken
    assert all(np.array_equal(counted.frame(t), hand) for t in (1.6, 2.0))
    late = [counted.frame(10.0) for _ in range(5)]  # a node that fell behind asks late
    assert sum(np.array_equal(f, hand) for f in late) == 3 and np.array_equal(late[-1], empty)
    assert not counted.showing(10.0)
    # a tutor that got its frames in time ends the showing at show_duration
    tutor_frames = [tutor.frame(1.5 + 0.1 * k) for k in range(8)]
    assert all(np.array_equal(f, hand) for f in tutor_frames)
    assert not tutor.showing(3.1) and np.array_equal(tutor.frame(3.1), tutor.empty_frame)
