"""Touch episodes from the reward stream: runs per forearm, gaps, answers, attribution."""

import pytest
from rps_session.touches import SAMPLE_PERIOD_S, TOUCH_GAP_S, TouchSegmenter, latest_before, touch_episodes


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
