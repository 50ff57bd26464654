"""Touch episodes from the reward stream: runs per forearm, gaps, answers, attribution."""

import numpy as np
import pytest
from rps_session.touches import (
    SAMPLE_PERIOD_S,
    TOUCH_GAP_S,
    TouchSegmenter,
    latest_before,
    skin_touches,
    touch_episodes,
)


def press(t0, seconds, reward, period=SAMPLE_PERIOD_S):
    return [(t0 + k * period, reward) for k in range(round(seconds / period))]


def test_one_press_is_one_touch_with_its_total_onset_and_length():
    (touch,) = touch_episodes(press(3.0, 1.0, 0.02))
    assert touch.side == "left" and touch.onset == pytest.approx(3.0)
    assert touch.length == pytest.approx(1.0) and touch.total == pytest.approx(1.0) and touch.samples == 50


def test_a_burst_gap_shorter_than_the_gap_keeps_one_touch_and_a_longer_one_splits():
    bursty = press(0.0, 0.4, 0.02) + press(0.4 + TOUCH_GAP_S * 0.9, 0.4, 0.02)
    assert len(touch_episodes(bursty)) == 1
    apart = press(0.0, 0.4, 0.02) + press(0.4 + TOUCH_GAP_S * 1.2, 0.4, 0.02)
    assert [t.total for t in touch_episodes(apart)] == pytest.approx([0.4, 0.4])


def test_the_two_forearms_are_two_touches_even_when_they_overlap():
    samples = sorted(press(1.0, 1.0, 0.02) + press(1.5, 1.0, -0.01))
    left, right = touch_episodes(samples)
    assert (left.side, right.side) == ("left", "right")
    assert left.total == pytest.approx(1.0) and right.total == pytest.approx(-0.5)


def test_a_touch_still_under_way_at_the_next_answer_stays_one_touch():
    (touch,) = touch_episodes(press(0.0, 2.0, 0.02))
    assert touch.total == pytest.approx(2.0)


def test_the_streaming_segmenter_reports_a_touch_once_its_gap_has_passed():
    seg = TouchSegmenter()
    for t, r in press(0.0, 0.5, 0.02):
        assert seg.add(t, r) == []
    assert seg.close(0.5 + TOUCH_GAP_S * 0.5) == []
    (touch,) = seg.close(0.5 + TOUCH_GAP_S * 1.5)
    assert touch.total == pytest.approx(0.5) and seg.close() == []


def test_a_touch_belongs_to_the_latest_answer_before_its_onset():
    answers = [10.0, 20.0, 30.0]
    assert latest_before(answers, 9.9) is None
    assert latest_before(answers, 10.0) == 0
    assert latest_before(answers, 27.0) == 1  # 7 s late, after the next "go": still trial 1's
    assert latest_before(answers, 31.0) == 2


def skin_press(t0, seconds, start, value=255.0, period=SAMPLE_PERIOD_S):
    values = np.zeros(384, np.float32)
    values[start:start + 24] = value
    return [(t0 + k * period, values) for k in range(round(seconds / period))]


def test_skin_touches_split_presses_on_other_taxels_even_without_a_gap():
    left = skin_press(1.0, 1.0, 10) + skin_press(2.0, 1.0, 200)  # a new press lands elsewhere
    rewards = [(t, 0.02) for t, _ in left]
    first, second = skin_touches({"left": left, "right": []}, rewards)
    assert (first.onset, second.onset) == pytest.approx((1.0, 2.0))
    assert first.total == pytest.approx(1.0) and second.total == pytest.approx(1.0) and first.samples == 50


def test_skin_touches_keep_a_finger_that_slides_and_pair_each_sample_with_its_reward():
    left = skin_press(1.0, 0.5, 10) + skin_press(1.5, 0.5, 14)  # 20 of 28 taxels shared
    right = skin_press(1.2, 0.4, 100)
    rewards = sorted([(t, 0.02) for t, _ in left] + [(t, -0.01) for t, _ in right])
    touches = skin_touches({"left": left, "right": right}, rewards)
    assert [(tc.side, tc.samples) for tc in touches] == [("left", 50), ("right", 20)]
    assert [tc.total for tc in touches] == pytest.approx([1.0, -0.2])


def test_skin_below_the_contact_threshold_is_no_touch():
    assert skin_touches({"left": skin_press(0.0, 1.0, 10, value=5.0)}, []) == []
