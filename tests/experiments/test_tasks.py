"""The bench's tasks: rpsls's rules and network, the reversal at half time, and no feedback after
the extinction's start (rps_experiments.tasks)."""

import numpy as np
import pytest
from rps_common.vocabulary import Outcome
from rps_experiments.offline_session import run_session
from rps_experiments.tasks import EXTINCTION_AFTER_S, TASKS
from rps_learner.params import LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy

from rps_common import rules


def test_rpsls_each_move_beats_two_and_loses_to_two():
    task = TASKS["rpsls"]
    assert task.n_stimuli == 25
    mask = task.correct_mask(0.0, 3600.0)
    assert mask.shape == (25, 3) and (mask.sum(axis=1) == 1).all()
    wins = [[task.correct_action(task.stimulus(r, t), 0, 1) for t in range(5)] for r in range(5)]
    for robot in range(5):
        row = wins[robot]
        assert row.count(Outcome.I_WIN) == 2 and row.count(Outcome.YOU_WIN) == 2 and row[robot] == Outcome.NO_ONE_WINS
        for tutor in range(5):  # antisymmetric: what one wins the other loses
            if robot != tutor:
                assert {row[tutor], wins[tutor][robot]} == {Outcome.I_WIN, Outcome.YOU_WIN}
    rock, lizard, spock = 0, 3, 4
    assert wins[rock][lizard] == Outcome.I_WIN and wins[rock][spock] == Outcome.YOU_WIN


def test_rpsls_grows_the_network_so_that_its_groups_fit():
    p = TASKS["rpsls"].learner_params(LearnerParams())
    assert p.n_inputs == 25 and p.n_excitatory >= 28 * 50 and p.p_connect == 0.1
    assert p.n_excitatory / p.n_neurons == pytest.approx(620 / 800, abs=1e-3)
    p.validate()
    assert TASKS["rps"].learner_params(LearnerParams()) == LearnerParams()


def test_the_reversal_swaps_wins_and_losses_at_half_time_and_keeps_draws():
    task = TASKS["reversal"]
    for s in range(9):
        before, after = task.correct_action(s, 1799.0, 3600.0), task.correct_action(s, 1800.0, 3600.0)
        assert before == rules.correct_action(s)
        assert after == {0: 1, 1: 0, 2: 2}[before]


def test_extinction_gives_no_feedback_from_its_start_and_rps_is_the_experiment():
    tutor = TutorPolicy()
    ext = run_session(3, 31, LearnerParams(rule="td"), tutor=tutor, task="extinction")
    late = [t for t in ext.trials if t["t_go"] >= EXTINCTION_AFTER_S]
    early = [t for t in ext.trials if t["t_go"] < EXTINCTION_AFTER_S - 10]
    assert late and not any(t["feedback_given"] for t in late)
    assert all(t["feedback_given"] for t in early)
    rps = run_session(3, 31, LearnerParams(rule="td"), tutor=tutor)
    assert [t["answer"] for t in rps.trials] == [t["answer"] for t in ext.trials][: len(rps.trials)]
    assert np.array_equal(rps.pathway_snapshots[:30], ext.pathway_snapshots[:30])  # the same until it stops
