"""Every learning rule behind one interface: built by name, saved and loaded whole, and td's
values and eligibility as its equations say (rps_learner.learners, rps_learner.td)."""

import math

import numpy as np
import pytest
from rps_learner.learner_loop import LearnerLoop
from rps_learner.learners import load_learner, make_learner
from rps_learner.network import RCHPNetwork, StateFileError
from rps_learner.params import LearnerParams
from rps_learner.td import TabularTD


def drive(learner, trials: int, seed: int = 5) -> LearnerLoop:
    """Trials of random stimuli; reward +1 for answer (stimulus % 3), else -1, 1 s after it."""
    loop = LearnerLoop(learner)
    rng = np.random.default_rng(seed)
    for _ in range(trials):
        loop.on_robot_move(int(rng.integers(3)))
        loop.on_tutor_move(int(rng.integers(3)))
        answer = None
        while answer is None:
            answer = loop.step()
        loop.run(5)
        loop.on_reward(1.0 if answer.action == answer.stimulus % 3 else -1.0)
        loop.run(30)
    return loop


@pytest.mark.parametrize("rule", ["rchp", "hebbian", "eh", "td"])
def test_each_rule_is_saved_and_loaded_whole_and_goes_on_bit_for_bit(tmp_path, rule):
    learner = make_learner(LearnerParams(rule=rule), seed=4)
    assert learner.params.rule == rule
    drive(learner, 3)
    learner.save(tmp_path / "s.npz", extra={"trial": 2})
    loaded = load_learner(tmp_path / "s.npz")
    assert type(loaded) is type(learner) and loaded.state_digest() == learner.state_digest()
    assert loaded.saved_extra == {"trial": 2}
    drive(learner, 2, seed=9)
    drive(loaded, 2, seed=9)
    assert loaded.state_digest() == learner.state_digest()


def test_td_learns_a_rule_its_reward_teaches_and_never_knows_it():
    loop = drive(make_learner(LearnerParams(rule="td"), seed=1), 120)
    Q = loop.net.pathways()
    assert Q.shape == (9, 3)
    assert all(np.argmax(Q[s]) == s % 3 for s in range(9))  # every cell learnt
    late = drive(loop.net, 30, seed=11)  # the same learner, 30 more trials
    assert late.counts["answers"] == 30


def test_td_credits_an_answer_by_its_eligibility_at_the_reward():
    """Q += td_rate e (r - Q), with e = 1 at the answer's feedback decaying as exp(-t / td_tau_e)."""
    p = LearnerParams(rule="td", td_rate=0.5, td_tau_e=2.0)
    td = TabularTD(p, seed=0)
    td.set_input(4)
    td.set_action_feedback(td.choice[0])
    a = int(td.choice[0])
    reward = np.zeros(10)
    reward[4] = 1.0  # at the fifth step: 1.0 s after the feedback (dt = 0.2)
    rec = td.advance(10, reward)
    assert td.Q[4, a] == pytest.approx(0.5 * math.exp(-1.0 / 2.0))
    assert np.count_nonzero(td.Q) == 1
    assert rec.output_activity[:, a].tolist() == [1.0] * 10 and rec.output_activity.sum() == 10
    assert td.e[4, a] == pytest.approx(math.exp(-2.0 / 2.0))  # decayed over all 10 steps


def test_td_epsilon_greedy_takes_the_best_answer_but_epsilon_of_the_time():
    p = LearnerParams(rule="td", td_policy="epsilon", td_epsilon=0.2)
    td = TabularTD(p, seed=3)
    td.Q[0] = [0.0, 1.0, 0.0]
    picks = []
    for _ in range(3000):
        td.set_input(0)
        picks.append(int(td.choice[0]))
    best = np.mean(np.array(picks) == 1)
    assert best == pytest.approx(0.8 + 0.2 / 3, abs=0.03)


def test_an_unknown_rule_or_policy_is_refused_and_the_network_takes_only_its_own():
    with pytest.raises(ValueError, match="rule='sarsa' must be one of: rchp, hebbian, eh, td"):
        LearnerParams(rule="sarsa").validate()
    with pytest.raises(ValueError, match="td_policy"):
        LearnerParams(td_policy="greedy").validate()
    with pytest.raises(ValueError, match="not a rule of the network"):
        RCHPNetwork(LearnerParams(rule="td"))


def test_a_state_file_of_an_unknown_kind_is_refused_by_name(tmp_path):
    path = tmp_path / "s.npz"
    make_learner(LearnerParams(rule="td")).save(path)
    with pytest.raises(StateFileError, match="format 'rps_learner.td_state/1', expected"):
        RCHPNetwork.load(path)
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(StateFileError, match="bad.npz: not a learner state file"):
        load_learner(tmp_path / "bad.npz")
