"""The learner node's core: trial events in, answers out, step by step."""

import numpy as np
import pytest
from rps_common.protocol import TrialProtocol
from rps_learner.learner_loop import PAIR_WINDOW, LearnerLoop
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams

PARAMS = LearnerParams()


def test_answer_matches_a_hand_driven_network_and_timings_follow_the_protocol():
    proto = TrialProtocol()
    loop = LearnerLoop(RCHPNetwork(PARAMS, seed=3), proto)
    ref = RCHPNetwork(PARAMS, seed=3)
    for _ in range(10):
        loop.step()
    ref.advance(10)
    loop.on_robot_move(1)
    loop.on_tutor_move(2)  # stimulus 3 * 1 + 2 = 5
    assert loop.net.active_input == 5
    answers = [loop.step() for _ in range(1 + loop.readout_steps)]
    assert all(a is None for a in answers[:-1]) and answers[-1] is not None
    ref.set_input(5)
    rec = ref.advance(1 + loop.readout_steps)
    expected = int(np.argmax(rec.output_activity[1:].mean(axis=0)))
    assert answers[-1].action == expected and answers[-1].stimulus == 5
    assert loop.net.active_action == expected
    assert np.array_equal(loop.net.w, ref.w)
    # input off after input_duration, feedback off after feedback_duration
    steps_to_input_off = loop.input_steps - (1 + loop.readout_steps)
    for _ in range(steps_to_input_off):
        loop.step()
    assert loop.net.active_input is None and loop.net.active_action == expected
    for _ in range(loop.feedback_steps - steps_to_input_off):
        loop.step()
    assert loop.net.active_action is None


def test_pairing_early_duplicate_and_late_tutor_moves():
    loop = LearnerLoop(RCHPNetwork(PARAMS, seed=1))
    loop.on_tutor_move(0)  # seen a little before the robot's move arrives
    loop.step()
    loop.on_robot_move(2)
    assert loop.net.active_input == 6
    assert loop.on_tutor_move(1) is False and loop.counts["duplicate_tutor_move"] == 1
    assert loop.net.active_input == 6
    for _ in range(60):
        loop.step()
    loop.on_robot_move(0)
    for _ in range(int(PAIR_WINDOW / PARAMS.dt) + 2):
        loop.step()
    loop.on_tutor_move(1)  # too late for trial 1
    assert loop.net.active_input is None and loop.counts["stimuli"] == 1
    assert loop.waiting_tutor_move and loop.counts["stale_tutor_move"] == 0
    loop.on_tutor_move(2)  # a newer sighting replaces the waiting one
    assert loop.counts["stale_tutor_move"] == 1
    for _ in range(int(PAIR_WINDOW / PARAMS.dt) + 2):
        loop.step()
    loop.on_robot_move(1)  # the waiting move is too old for this trial
    assert loop.counts["stale_tutor_move"] == 2 and not loop.waiting_tutor_move
    assert loop.counts["stimuli"] == 1


def test_rewards_between_steps_enter_as_one_impulse():
    loop = LearnerLoop(RCHPNetwork(PARAMS, seed=2))
    loop.on_reward(0.25)
    loop.on_reward(0.25)
    loop.step()
    m1 = loop.net.modulation
    other = RCHPNetwork(PARAMS, seed=2)
    other.advance(1, np.array([0.5]))
    assert m1 == other.modulation and m1 > 0
    with pytest.raises(ValueError, match="finite"):
        loop.on_reward(float("nan"))
    with pytest.raises(ValueError, match="out of range"):
        loop.on_robot_move(3)


def test_running_many_steps_at_once_equals_stepping_one_at_a_time():
    """The offline harness advances in chunks between events; the node steps one at a time."""
    stepped, chunked = LearnerLoop(RCHPNetwork(PARAMS, seed=4)), LearnerLoop(RCHPNetwork(PARAMS, seed=4))
    singles, answers_chunked = [], []
    for loop in (stepped, chunked):
        loop.on_reward(0.7)
        loop.on_robot_move(2)
        loop.on_tutor_move(0)
    for _ in range(40):
        singles.append(stepped.step())
    got, rec = chunked.run(40)
    answers_chunked += got
    made = [a for a in singles if a is not None]
    assert len(made) == len(answers_chunked) == 1
    assert made[0].action == answers_chunked[0].action
    assert np.array_equal(made[0].activity, answers_chunked[0].activity)
    assert rec.output_activity.shape == (40, PARAMS.n_outputs) and rec.modulation[0] > 0
    assert np.array_equal(stepped.net.w, chunked.net.w) and np.array_equal(stepped.net.v, chunked.net.v)
    assert stepped.net.active_input is chunked.net.active_input is None
    assert stepped.net.active_action is chunked.net.active_action is None
    assert chunked.run(0)[1].modulation.shape == (0,)
