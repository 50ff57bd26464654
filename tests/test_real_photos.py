"""The shipped model on the only real photographs we have (tests/data/real_photos, from OpenCV's
documentation as Debian ships it): eight of an open hand, three of people with no hand in view."""

import json
from pathlib import Path

import pytest
from rps_perception.classifier import GestureClassifier
from rps_perception.dataset import CASTS, dimmer, farther, fit_to_camera, list_images, read_rgb, tinted

from rps_perception import eval_gestures

PHOTOS = Path(__file__).parent / "data" / "real_photos"


def test_rps_eval_gestures_reads_every_real_photo_right(capsys):
    assert eval_gestures.main(["--data", str(PHOTOS), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n"] == 11 and res["unreadable"] == 0
    assert res["classes"] == ["paper", "none"] and res["confusion"] == [[8, 0], [0, 3]]


@pytest.mark.parametrize("scale", [0.7, 0.5])
def test_real_photos_are_read_right_from_farther_away(scale):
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
    hands are lost (session 18: 8 of 11 right at 0.35)."""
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
    (session 18: 20 of 22 right with it, 16 without)."""
    with_look, without = GestureClassifier(), GestureClassifier(balance_look=False)
    right = right_without = 0
    for cast in ("cooler", "green"):
        for path, label in list_images(PHOTOS):
            frame = tinted(fit_to_camera(read_rgb(path)), CASTS[cast])
            right += with_look.classify(frame).label == label
            right_without += without.classify(frame).label == label
    assert right >= 20 and right > right_without
