"""Every look made once and the classifier's choice replayed over them (bench/looks/replay.py):
the replay must give what the classifier itself gives, with all looks and with some left out."""

import math

import numpy as np
import pytest
from looks.replay import by_class, compare, look_names, record, replay
from rps_perception.classifier import GestureClassifier
from rps_perception.paired import paired_p_value
from rps_tutor_sim.hand_renderer import CLASSES, render_scene, scene_rng

# seed-2 frames: 8 and 240 are rocks that only the segments look finds, 112 one that a retry box
# finds, 244 a rock misread at a later look; 3, 7 and 11 show no hand (every look is made); 1 is
# a paper found at the first look as a weak colour part (so looked at again), 2 and 4 clear at once
INDICES = (8, 240, 112, 244, 3, 7, 11, 1, 2, 4)


@pytest.fixture(scope="module")
def frames():
    scenes = [render_scene(CLASSES[i % 4], scene_rng(2, i)) for i in INDICES]
    return [s.image for s in scenes], [s.label for s in scenes]


@pytest.fixture(scope="module")
def clf():
    return GestureClassifier()


@pytest.fixture(scope="module")
def records(clf, frames):
    return [record(clf, f, t) for f, t in zip(*frames, strict=True)]


def test_every_look_is_recorded_in_order_with_its_name_and_time(records):
    for r in records:
        assert r.looks[0].name == "first" and all(k.seconds > 0 for k in r.looks)
    none_frame = records[INDICES.index(3)]
    assert len(none_frame.looks) >= 3  # a frame without a hand gets the later looks
    assert look_names(records)[:3] == ["retry 1", "retry 2", "segments"]


def test_the_replay_of_all_looks_is_what_classify_answers(clf, frames, records):
    for f, r in zip(frames[0], records, strict=True):
        answer, seconds, made = replay(clf, r)
        truth = clf.classify(f)
        assert (answer.label, answer.margin) == (truth.label, pytest.approx(truth.margin, abs=1e-6))
        assert 1 <= made <= len(r.looks) and seconds > 0
    assert replay(clf, records[INDICES.index(2)])[2] == 1  # a clear first-look hand: no other look
    assert replay(clf, records[INDICES.index(1)])[2] > 1  # a weak part: the later looks too


def test_leaving_looks_out_replays_the_classifier_without_them(clf, frames, records):
    one_look = GestureClassifier(retry_skins=(), segments=False, dark_look=False, balance_look=False)
    no_segments = GestureClassifier(segments=False)
    names = look_names(records)
    for f, r in zip(frames[0], records, strict=True):
        assert replay(clf, r, names)[0].label == one_look.classify(f).label
        assert replay(clf, r, ["segments"])[0].label == no_segments.classify(f).label
    rock = records[INDICES.index(8)]
    assert replay(clf, rock)[0].label == "rock" and replay(clf, rock, ["segments"])[0].label == "none"


def test_compare_counts_what_each_policy_gains_and_loses(clf, records):
    results = compare(clf, records, [("segments",), tuple(look_names(records))])
    base, no_segments, one = results
    assert base.without == () and base.gains == base.losses == 0
    n = len(records)
    for r in results:
        assert r.accuracy - base.accuracy == pytest.approx((r.gains - r.losses) / n)
    assert no_segments.losses >= 2 and one.looks_per_frame == 1.0 and one.ms_per_frame < base.ms_per_frame
    assert np.isclose(base.looks_per_frame, np.mean([replay(clf, r)[2] for r in records]))


def test_by_class_splits_the_frames_time_and_accuracy_by_their_true_class(clf, records):
    base = compare(clf, records, [])[0]
    rows = by_class(clf, records)
    assert [r.truth for r in rows] == ["rock", "none", "paper", "scissors"]  # as first seen in INDICES
    assert sum(r.frames for r in rows) == len(records)
    n = len(records)
    assert sum(r.frames * r.accuracy for r in rows) / n == pytest.approx(base.accuracy)
    assert sum(r.frames * r.ms_per_frame for r in rows) / n == pytest.approx(base.ms_per_frame)
    assert sum(r.frames * r.looks_per_frame for r in rows) / n == pytest.approx(base.looks_per_frame)
    none = next(r for r in rows if r.truth == "none")
    assert none.looks_per_frame >= 3  # no hand: every later look is made
    one = {r.truth: r for r in by_class(clf, records, look_names(records))}
    assert all(r.looks_per_frame == 1.0 for r in one.values()) and one["none"].ms_per_frame < none.ms_per_frame


def test_the_paired_p_value_is_mcnemars_exact_test():
    assert paired_p_value(0, 0) == 1.0 and paired_p_value(5, 5) == 1.0
    assert paired_p_value(10, 2) == pytest.approx(2 * sum(math.comb(12, k) for k in range(3)) / 2**12)
    assert paired_p_value(2, 10) == paired_p_value(10, 2)  # two-sided
    assert paired_p_value(7, 3) > 0.3 > 0.05 > paired_p_value(10, 1)
    with pytest.raises(ValueError, match="must be >= 0"):
        paired_p_value(-1, 3)
