"""The shipped model on the only real photographs we have (tests/data/real_photos, from OpenCV's
documentation as Debian ships it): eight of an open hand, three of people with no hand in view."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from rps_perception.classifier import GestureClassifier
from rps_perception.dataset import fit_to_camera, list_images, read_rgb

from rps_perception import eval_gestures

PHOTOS = Path(__file__).parent / "data" / "real_photos"


def test_rps_eval_gestures_reads_every_real_photo_right(capsys):
    assert eval_gestures.main(["--data", str(PHOTOS), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n"] == 11 and res["unreadable"] == 0
    assert res["classes"] == ["paper", "none"] and res["confusion"] == [[8, 0], [0, 3]]


def _shrunk(rgb: np.ndarray, scale: float) -> np.ndarray:
    """The camera frame of the photo taken from farther away: shrunk about its centre, edges
    replicated out to 320x240 (as `fit_to_camera` pads)."""
    small = cv2.resize(rgb, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    top, left = (240 - small.shape[0]) // 2, (320 - small.shape[1]) // 2
    return cv2.copyMakeBorder(small, top, 240 - small.shape[0] - top, left, 320 - small.shape[1] - left,
                              cv2.BORDER_REPLICATE)


@pytest.mark.parametrize("scale", [0.7, 0.5])
def test_real_photos_are_read_right_from_farther_away(scale):
    clf = GestureClassifier()
    wrong = []
    for path, label in list_images(PHOTOS):
        got = clf.classify(_shrunk(fit_to_camera(read_rgb(path)), scale))
        if got.label != label:
            wrong.append((path.name, got.label, round(got.margin, 2)))
    assert wrong == []
