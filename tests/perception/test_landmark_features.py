"""The landmark features and the kinematic hands the shipped landmark model learns from."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rps_perception.hand_kinematics import CURLED, STRAIGHT, _is_a_move, finger_states, hand_points, sample_poses
from rps_perception.landmark_features import N_FEATURES, features_of, hand_frame, landmark_features

HANDS = [p.points for p in sample_poses(3, seed=5)]


@settings(max_examples=60, deadline=None)
@given(k=st.integers(0, len(HANDS) - 1), angle=st.floats(-np.pi, np.pi), scale=st.floats(0.05, 40),
       shift=st.tuples(st.floats(-500, 500), st.floats(-500, 500)), mirror=st.booleans())  # fmt: skip
def test_features_do_not_change_with_place_size_angle_or_side(k, angle, scale, shift, mirror):
    p = HANDS[k]
    c, s = np.cos(angle), np.sin(angle)
    q = p @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T * scale + [*shift, 0]
    if mirror:
        q = q * [-1, 1, 1]
    assert np.allclose(landmark_features(p), landmark_features(q), atol=1e-4)


def test_the_hand_frame_puts_the_wrist_at_zero_and_the_middle_knuckle_up():
    f = hand_frame(HANDS[4])
    assert np.allclose(f[0], 0) and f[9, 0] == pytest.approx(0, abs=1e-9) and f[9, 1] > 0
    assert f[5, 0] > f[17, 0]  # the index knuckle right of the little finger's


def test_features_of_many_are_the_features_of_each():
    many = features_of(HANDS)
    assert many.shape == (len(HANDS), N_FEATURES) and many.dtype == np.float32
    assert np.allclose(many[7], landmark_features(HANDS[7]))
    assert features_of([]).shape == (0, N_FEATURES)


def test_the_kinematic_hands_are_seeded():
    a, b, c = sample_poses(2, seed=1), sample_poses(2, seed=1), sample_poses(2, seed=2)
    assert all(np.array_equal(x.points, y.points) for x, y in zip(a, b, strict=True))
    assert not np.allclose(a[0].points, c[0].points)
    assert [p.label for p in a] == ["rock", "rock", "paper", "paper", "scissors", "scissors", "none", "none"]


def test_each_move_bends_the_fingers_it_should():
    rng = np.random.default_rng(0)

    def tip_reach(label):  # fingertip distance from the wrist over the knuckle's, index..pinky
        p = hand_points(label, rng)
        return np.array([np.linalg.norm(p[t]) / np.linalg.norm(p[t - 3]) for t in (8, 12, 16, 20)])

    for _ in range(20):
        rock, paper, scissors = tip_reach("rock"), tip_reach("paper"), tip_reach("scissors")
        assert (rock < 1.3).all() and (paper > 1.5).all()
        assert (scissors[:2] > 1.5).all() and (scissors[2:] < 1.3).all()


def test_a_none_pose_is_never_one_of_the_moves():
    rng = np.random.default_rng(3)
    for _ in range(200):
        assert not _is_a_move(finger_states("none", rng))
    assert _is_a_move(dict.fromkeys(("index", "middle", "ring", "pinky"), CURLED))
    assert _is_a_move({"index": STRAIGHT, "middle": STRAIGHT, "ring": CURLED, "pinky": CURLED})
