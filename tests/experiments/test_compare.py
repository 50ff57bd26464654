"""rps-compare: the conditions, the tasks' measures, and the command end to end with the
experiment's seeding (rps_experiments.compare)."""

import csv
import json

import numpy as np
import pytest
from rps_common.protocol import TrialProtocol
from rps_experiments.experiment import run_experiment
from rps_learner.params import LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy

from rps_experiments import compare


def test_the_conditions_move_one_factor_at_a_time_from_the_paper_s():
    conds = compare.conditions()
    assert [c.name for c in conds] == ["paper", "delay_max=0", "delay_max=10", "delay_max=20", "p_missing=0.2",
                                       "p_missing=0.4", "p_wrong=0.1", "p_wrong=0.2"]  # fmt: skip
    tutors = {c.name: c.tutor(TutorPolicy()) for c in conds}
    assert tutors["paper"].delay_max == 5.0 and tutors["paper"].intensity_spread == compare.HUMAN_INTENSITY_SPREAD
    assert (tutors["delay_max=20"].delay_max, tutors["delay_max=20"].p_missing) == (20.0, 0.0)
    assert (tutors["p_wrong=0.2"].p_wrong, tutors["p_wrong=0.2"].delay_max) == (0.2, 5.0)
    assert compare.conditions("paper") == conds[:1]


def test_the_task_measures():
    t_go = np.arange(0, 3600, 10.0)  # 360 answers, one every 10 s
    correct = np.ones(len(t_go), dtype=bool)
    correct[:5] = False  # 5 early errors
    correct[200:203] = False  # 3 after the half (t = 2000 s)
    rev = compare.measure_run("reversal", t_go, correct, 60)
    assert (rev["errors"], rev["errors_before_reversal"], rev["errors_after_reversal"]) == (8, 5, 3)
    ext = compare.measure_run("extinction", t_go, correct, 60)
    assert ext["minutes_lasting"] == 30.0  # never fell below the level: the whole rest of the run
    assert ext["errors_with_feedback"] == 5 and ext["accuracy_without_feedback"] == pytest.approx(177 / 180)
    correct[240:] = np.arange(120) % 3 == 0  # chance from t = 2400 s
    ext = compare.measure_run("extinction", t_go, correct, 60)
    first_low = next(i for i in range(240, 360) if correct[i - 19 : i + 1].mean() < compare.EXTINCTION_LEVEL)
    assert ext["minutes_lasting"] == pytest.approx((t_go[first_low] - 1800) / 60, abs=1e-3)


def test_compare_writes_its_table_figures_and_equals_the_experiment_run_for_run(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["--rules", "rchp", "td", "--tasks", "rps", "extinction", "--conditions", "paper", "--runs", "2",
            "--minutes", "31", "--seed", "7", "--workers", "1", "--out", str(out), "--quiet"]  # fmt: skip
    assert compare.main(argv) == 0
    report = json.loads((out / "compare.json").read_text())
    cells = {(c["rule"], c["task"]): c for c in report["cells"]}
    assert set(cells) == {("rchp", "rps"), ("rchp", "extinction"), ("td", "rps"), ("td", "extinction")}
    ext = cells[("td", "extinction")]["summary"]
    assert ext["minutes_lasting"]["n"] == 2 and ext["accuracy_without_feedback"]["n"] == 2
    rows = list(csv.DictReader(open(out / "compare.csv")))
    assert {r["measure"] for r in rows if r["task"] == "extinction"} >= {"minutes_lasting", "errors"}
    for task in ("rps", "extinction"):
        assert (out / f"compare_{task}.png").stat().st_size > 10_000
    table = (out / "compare.md").read_text()
    errors = cells[("td", "rps")]["summary"]["errors"]
    assert "| td | " + f"{errors['mean']:g} ({errors['min']:g}-{errors['max']:g})" in table
    assert "**extinction**: minutes lasting" in table
    tutor = compare.Condition("paper", 0.0).tutor(TutorPolicy())
    runs = run_experiment(2, 31, 7, 1, LearnerParams(), TrialProtocol(), tutor, show_progress=False)
    for mine, theirs in zip(cells[("rchp", "rps")]["runs"], runs, strict=True):
        assert mine["seed"] == theirs.seed and mine["errors"] == theirs.errors
        assert mine["correct"] == [int(t["correct"]) for t in theirs.trials]
    assert "rchp     rps" in capsys.readouterr().out


def test_extinction_needs_a_run_longer_than_its_feedback(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        compare.main(["--tasks", "extinction", "--minutes", "20", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2 and "extinction needs --minutes above 30" in capsys.readouterr().err
