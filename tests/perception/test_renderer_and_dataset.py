"""The hand renderer, the data-set tools and the debouncer (no ROS)."""

import numpy as np
import pytest
from rps_perception.dataset import CASTS, DatasetError, dimmer, fit_to_camera, list_images, tinted
from rps_perception.stability import GestureDebouncer
from rps_tutor_sim.hand_renderer import render_scene, scene_rng


def test_debouncer_publishes_once_per_showing():
    d = GestureDebouncer(stable_frames=3, release_frames=2)
    seq = ["none", "rock", "paper", "paper", "paper", "paper", "rock", "paper", "none", "paper", "paper", "paper"]
    out = [d.update(s) for s in seq]
    # paper stable at frame 5 -> published; flicker and a one-frame gap do not re-publish
    assert [o for o in out if o] == ["paper"] and out[4] == "paper"
    d2 = GestureDebouncer(stable_frames=2, release_frames=2)
    seq2 = ["rock", "rock", "none", "none", "scissors", "scissors"]
    assert [o for o in (d2.update(s) for s in seq2) if o] == ["rock", "scissors"]


def test_renderer_is_deterministic_and_labels_right():
    a = render_scene("paper", scene_rng(5, 3))
    b = render_scene("paper", scene_rng(5, 3))
    c = render_scene("paper", scene_rng(5, 4))
    assert a.image.shape == (240, 320, 3) and a.image.dtype == np.uint8
    assert np.array_equal(a.image, b.image) and not np.array_equal(a.image, c.image)
    assert a.label == "paper" and a.hand_mask.sum() > 300
    none = render_scene("none", scene_rng(5, 5))
    assert none.label == "none" and not none.hand_mask.any()


def test_renderer_varies_skin_tone_and_hand_size():
    tones, sizes = [], []
    for i in range(40):
        s = render_scene("rock", scene_rng(9, i))
        tones.append(s.image[s.hand_mask].mean())
        sizes.append(s.palm_width)
    assert max(tones) - min(tones) > 80 and max(sizes) / min(sizes) > 1.6


def test_fit_to_camera_keeps_aspect_ratio():
    img = np.zeros((480, 1280, 3), np.uint8)
    img[:, 600:680] = 255  # a vertical bar in the middle
    out = fit_to_camera(img)
    assert out.shape == (240, 320, 3)
    cols = np.flatnonzero(out[120, :, 0] > 127)
    assert 148 <= cols.min() and cols.max() <= 171  # 80 px -> 20 px, centred, not stretched


def test_list_images_errors(tmp_path):
    with pytest.raises(DatasetError, match="not a directory"):
        list_images(tmp_path / "nope")
    with pytest.raises(DatasetError, match="no images"):
        list_images(tmp_path)


def test_renderer_shows_close_ups_with_the_fingers_in_view():
    from rps_tutor_sim.hand_renderer import CLOSE_UP_PALM_PX, PALM_PX

    close = 0
    for i in range(60):
        s = render_scene("paper", scene_rng(13, i))
        assert PALM_PX[0] <= s.palm_width <= CLOSE_UP_PALM_PX[1]
        if s.palm_width > PALM_PX[1]:
            close += 1
            assert s.meta["centre"][1] >= min(1.6 * s.palm_width, 240 - 0.5 * s.palm_width) - 0.1
    assert 2 <= close <= 20  # about 15 % of 60


def test_cast_gains_balance_a_tinted_frame_and_leave_a_grey_one():
    from rps_perception import classifier

    assert classifier.cast_gains(np.full((60, 80, 3), 120, np.uint8)) is None
    tinted = np.zeros((60, 80, 3), np.uint8)
    tinted[:] = (150, 120, 90)
    gains = classifier.cast_gains(tinted)
    assert gains is not None
    np.testing.assert_allclose(np.array([150, 120, 90]) * gains, 120, rtol=1e-4)  # every channel to the mean
    slight = np.full((60, 80, 3), 120, np.uint8)
    slight[..., 0] = 125  # a log gain of 0.03: under CAST_MIN
    assert classifier.cast_gains(slight) is None


def test_dimmer_scales_every_channel_and_checks_its_factor():
    rgb = np.array([[[200, 101, 3]]], np.uint8)
    assert dimmer(rgb, 0.5).tolist() == [[[100, 50, 2]]]  # rounded, half to even as OpenCV does
    same = dimmer(rgb, 1.0)
    assert same.tolist() == rgb.tolist() and same is not rgb
    for bad in (0.0, 1.5, -1.0):
        with pytest.raises(ValueError, match="factor"):
            dimmer(rgb, bad)


def test_tinted_scales_each_channel_by_its_gain_and_clips():
    rgb = np.array([[[200, 101, 3]]], np.uint8)
    assert tinted(rgb, (1.5, 0.5, 1.0)).tolist() == [[[255, 50, 3]]]  # clipped, rounded half to even
    same = tinted(rgb, CASTS["neutral"])
    assert same.tolist() == rgb.tolist() and same is not rgb
