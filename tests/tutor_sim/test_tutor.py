"""The simulated tutor's feedback policy and its showing of moves (no ROS)."""

from dataclasses import replace

import numpy as np
import pytest
from rps_common.protocol import TrialProtocol
from rps_tutor_sim.tutor_policy import TutorPolicy, decide_feedback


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
    with pytest.raises(ValueError, match="readout_window=nan"):
        TrialProtocol.from_mapping({"readout_window": float("nan")})
    with pytest.raises(ValueError, match="interval_min <= interval_max"):
        TrialProtocol.from_mapping({"interval_min": 12, "interval_max": 6})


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
