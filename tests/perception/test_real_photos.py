"""The shipped models of both front ends on the real photographs in tests/data/real_photos (from
OpenCV's documentation as Debian ships it): eight of an open hand, three of people without a
hand held up to the camera."""

import json
from pathlib import Path

import pytest
from rps_perception.classifier import GestureClassifier
from rps_perception.dataset import CASTS, dimmer, farther, fit_to_camera, list_images, read_rgb, tinted
from rps_perception.landmark_classifier import LandmarkClassifier

from rps_perception import eval_gestures

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


def test_rps_eval_gestures_reads_every_real_photo_right_with_the_skin_front_end(capsys):
    assert eval_gestures.main(["--data", str(PHOTOS), "--json", "--front-end", "skin"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n"] == 11 and res["unreadable"] == 0 and res["front_end"] == "skin"
    assert res["classes"] == ["paper", "none"] and res["confusion"] == [[8, 0], [0, 3]]


def landmark_truth(path: Path, label: str) -> str:
    """What the landmark front end should read: the folder's label, but for messi5.jpg, where the
    kicking footballer's open hand is in view (SOURCES.md)."""
    return "paper" if path.name == "messi5.jpg" else label


def test_rps_eval_gestures_reads_every_real_photo_right_with_the_landmark_front_end(capsys):
    assert eval_gestures.main(["--data", str(PHOTOS), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n"] == 11 and res["front_end"] == "landmarks"
    assert res["confusion"] == [[8, 0], [1, 2]]  # none/: the two portraits, and messi5's open hand
    clf = LandmarkClassifier()
    assert [(p.name, clf.classify(read_rgb(p)).label) for p, lab in list_images(PHOTOS)] == [
        (p.name, landmark_truth(p, lab)) for p, lab in list_images(PHOTOS)]  # fmt: skip


@pytest.mark.parametrize("condition", ["farther 0.5", "farther 0.35", "dimmer 0.6", "warm", "cooler"])
def test_real_photos_are_read_right_by_the_landmarks_farther_dimmer_and_under_casts(condition):
    """messi5's hand, 40 px tall at 320x240, is too small to find once shrunk: it is left out."""
    kind, _, value = condition.partition(" ")
    change = {"farther": lambda f: farther(f, float(value)), "dimmer": lambda f: dimmer(f, float(value))}.get(
        kind, lambda f: tinted(f, CASTS[kind]))  # fmt: skip
    clf = LandmarkClassifier()
    wrong = [(p.name, got.label) for p, lab in list_images(PHOTOS) if p.name != "messi5.jpg"
             for got in [clf.classify(change(fit_to_camera(read_rgb(p))))] if got.label != lab]  # fmt: skip
    assert wrong == []


@pytest.mark.parametrize("scale", [0.7, 0.5])
def test_real_photos_are_read_right_from_farther_away_by_the_skin_front_end(scale):
    """Shrunk about their centre (``dataset.farther``): a hand farther from the camera."""
    clf = GestureClassifier()
    wrong = []
    for path, label in list_images(PHOTOS):
        got = clf.classify(farther(fit_to_camera(read_rgb(path)), scale))
        if got.label != label:
            wrong.append((path.name, got.label, round(got.margin, 2)))
    assert wrong == []


@pytest.mark.parametrize("factor", [0.6, 0.35])
def test_real_photos_are_read_right_in_dimmer_light_through_the_dark_look(factor):
    """Darkened (``dataset.dimmer``): skin's chroma falls out of the skin boxes, and the last look,
    at the frame brightened (classifier.DARK_LOOK), finds the hands again.  Without it some of the
    hands are lost (8 of 11 right at 0.35)."""
    with_look, without = GestureClassifier(), GestureClassifier(dark_look=False)
    wrong, lost = [], 0
    for path, label in list_images(PHOTOS):
        frame = dimmer(fit_to_camera(read_rgb(path)), factor)
        got = with_look.classify(frame)
        if got.label != label:
            wrong.append((path.name, got.label, round(got.margin, 2)))
        lost += without.classify(frame).label != label
    assert wrong == []
    assert lost >= 1  # the look is what reads them


def test_real_photos_under_a_colour_cast_are_read_through_the_balance_look():
    """White balances of fluorescent tubes and of a cool LED (dataset.CASTS): the last
    look, at the frame white-balanced (classifier.BALANCE_LOOK), finds hands the skin boxes lose
    (20 of 22 right with it, 16 without)."""
    with_look, without = GestureClassifier(), GestureClassifier(balance_look=False)
    right = right_without = 0
    for cast in ("cooler", "green"):
        for path, label in list_images(PHOTOS):
            frame = tinted(fit_to_camera(read_rgb(path)), CASTS[cast])
            right += with_look.classify(frame).label == label
            right_without += without.classify(frame).label == label
    assert right >= 20 and right > right_without
