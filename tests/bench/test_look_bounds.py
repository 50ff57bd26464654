"""What limits a frame's answer (bench/looks/bounds.py, bench/look_bounds.py): the regions, the
reading of the hand's candidates, the choice among them, or a hand read where there is none."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from looks.bounds import (
    CAUSES,
    CHOICE,
    FALSE_HAND,
    MATCH_IOU,
    MISREAD,
    NOT_FOUND,
    FrameBound,
    bound_of,
    summarise,
)
from rps_perception.classifier import GestureClassifier
from rps_tutor_sim.hand_renderer import CLASSES, render_scene, scene_rng
from rps_tutor_sim.render_hands import render_dataset

ROOT = Path(__file__).resolve().parents[2]
# seed-2 frames whose answers the shipped model gets wrong, one for each cause: 0 a rock no look
# finds, 244 a rock whose candidates all read paper, 264 a rock a segment reads right but the
# frame is answered none, 215 a frame without a hand read as rock; 4 and 8 are read right
CASES = {0: NOT_FOUND, 244: MISREAD, 264: CHOICE, 215: FALSE_HAND, 4: None, 8: None}


@pytest.fixture(scope="module")
def clf():
    return GestureClassifier()


@pytest.fixture(scope="module")
def scenes():
    return {i: render_scene(CLASSES[i % 4], scene_rng(2, i)) for i in CASES}


def test_a_look_scores_the_candidates_its_answer_is_chosen_from(clf, scenes):
    for s in scenes.values():
        for frame in clf.looks(s.image):
            look = clf.scored_look(frame)
            forced = clf.read_look(frame, forced=True)
            assert len(look.candidates) == len(look.scores) == len(look.cls) == len(look.margin)
            assert 0 <= look.n_regions <= len(look.candidates)
            if look.candidates:
                assert float(look.margin.max()) == pytest.approx(forced.margin)
                k = int(np.argmax(look.margin))
                assert forced.label == clf.model.classes_[look.cls[k]]
                assert forced.part == (k >= look.n_regions)
            else:
                assert forced.label == "none"


def test_each_misread_frame_is_put_down_to_its_cause(clf, scenes):
    for i, cause in CASES.items():
        s = scenes[i]
        b = bound_of(clf, s.image, s.label, s.hand_mask if s.label != "none" else None)
        assert b.truth == s.label and b.answer == clf.classify(s.image).label
        assert b.cause == cause, i
        assert (b.best_look != "") == (b.best_iou >= MATCH_IOU)
        if cause is None:
            assert b.right and b.read_right and b.best_iou > 0.7
    # the same hand with an empty mask is held by no candidate
    s = scenes[244]
    empty = bound_of(clf, s.image, s.label, np.zeros_like(s.hand_mask))
    assert empty.best_iou == 0.0 and not empty.read_right and empty.cause == NOT_FOUND


def test_a_hand_frame_needs_its_mask_of_the_frames_size(clf, scenes):
    s = scenes[4]
    with pytest.raises(ValueError, match="hand mask"):
        bound_of(clf, s.image, s.label)
    with pytest.raises(ValueError, match=r"\(240, 320\)"):
        bound_of(clf, s.image, s.label, s.hand_mask[:100])


def test_the_bounds_count_what_a_better_reader_or_chooser_could_get_right():
    frames = [
        FrameBound("rock", "rock", 0.9, "first", True),
        FrameBound("rock", "none", 0.2, "", False),  # not found
        FrameBound("paper", "rock", 0.8, "first", False),  # misread
        FrameBound("scissors", "none", 0.7, "segments", True),  # the choice
        FrameBound("paper", "paper", 0.3, "", False),  # right from a part of the hand
        FrameBound("none", "rock", 0.0, "", False),
        FrameBound("none", "none", 0.0, "", False),
        FrameBound("none", "none", 0.0, "", False),
    ]
    b = summarise(frames)
    assert b.frames == 8 and b.accuracy == pytest.approx(4 / 8)
    assert b.found == pytest.approx((3 + 3) / 8)  # the three frames without a hand, three hands held
    assert b.read == pytest.approx((2 + 2) / 8)  # as read now: 2 of 3 without a hand; 2 hands read right
    assert b.causes == {NOT_FOUND: 1, MISREAD: 1, CHOICE: 1, FALSE_HAND: 1}
    assert list(b.causes) == list(CAUSES) and sum(b.causes.values()) == 8 - 4
    assert b.best_looks == {"first": 2, "segments": 1}
    with pytest.raises(ValueError):
        summarise([])


def _bench(*args):
    return subprocess.run([sys.executable, str(ROOT / "bench" / "look_bounds.py"), *args],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)  # fmt: skip


def test_the_bench_reads_a_masked_folder_and_refuses_one_without_masks(tmp_path):
    masked, plain = tmp_path / "masked", tmp_path / "plain"
    render_dataset(masked, 12, seed=5, workers=1, quiet=True, masks=True)
    render_dataset(plain, 4, seed=5, workers=1, quiet=True)
    run = _bench("--data", str(masked), "--json", "--figure", str(tmp_path / "bounds.png"))
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "bounds.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = json.loads(run.stdout)
    assert out["frames"] == 12 and set(out["causes"]) == set(CAUSES)
    assert out["accuracy"] == pytest.approx(1 - sum(out["causes"].values()) / 12)
    assert 0 <= out["read"] <= out["found"] <= 1
    run = _bench("--data", str(plain))
    assert run.returncode == 2 and "no hand mask" in run.stderr and "rps-render-hands --masks" in run.stderr
