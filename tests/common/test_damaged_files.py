"""Damaged model, checkpoint and image files: each reader either reads the file or raises its own
error naming the file (hypothesis truncates, flips, inserts and replaces bytes)."""

import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
from corruption import damaged
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

MODELS = Path(__file__).resolve().parents[2] / "src" / "rps_perception" / "rps_perception" / "models"
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _reader_cases(tmp_path_factory):
    from rps_learner.network import RCHPNetwork, StateFileError
    from rps_learner.params import LearnerParams
    from rps_perception.committee import load_model
    from rps_perception.dataset import DatasetError, read_rgb
    from rps_perception.elm import ModelFileError
    from rps_perception.landmark_classifier import load_landmark_model
    from rps_perception.landmark_models import LandmarkModelError

    where = tmp_path_factory.mktemp("good")
    state = where / "state.npz"
    RCHPNetwork(LearnerParams(), seed=1).save(state)
    photo = where / "hand.jpg"
    cv2.imwrite(str(photo), np.random.default_rng(0).integers(0, 255, (60, 80, 3), dtype=np.uint8))
    return {
        "gesture model": (MODELS / "gesture_elm.npz", load_model, ModelFileError),
        "landmark model": (MODELS / "landmark_elm.npz", load_landmark_model, (ModelFileError, LandmarkModelError)),
        "learner checkpoint": (state, RCHPNetwork.load, StateFileError),
        "image": (photo, read_rgb, DatasetError),
    }


@pytest.fixture(scope="module")
def readers(tmp_path_factory):
    return _reader_cases(tmp_path_factory)


@pytest.mark.parametrize("kind", ["gesture model", "landmark model", "learner checkpoint", "image"])
@SETTINGS
@given(data=st.data())
def test_a_damaged_file_is_read_or_refused_by_name(readers, tmp_path, kind, data):
    good_path, read, error = readers[kind]
    good = good_path.read_bytes()
    bad = tmp_path / f"damaged{good_path.suffix}"
    bad.write_bytes(data.draw(damaged(good)))
    try:
        read(bad)
    except error as exc:
        assert str(bad) in str(exc), exc
    # anything else escapes and fails the test


def test_the_gesture_node_and_eval_name_a_damaged_model(tmp_path):
    """The two ways a user meets a model: rps-eval-gestures --model and the node's model_path."""
    import subprocess
    import sys

    bad = tmp_path / "model.npz"
    shutil.copy(MODELS / "gesture_elm.npz", bad)
    bad.write_bytes(bad.read_bytes()[: 5000])
    photos = Path(__file__).resolve().parents[1] / "data" / "real_photos"
    cmd = [sys.executable, "-m", "rps_perception.eval_gestures", "--front-end", "skin", "--data", str(photos),
           "--model", str(bad)]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and str(bad) in lines[0], proc.stderr
    node = subprocess.run([sys.executable, "-m", "rps_perception.gesture_node", "--ros-args", "-p", "front_end:=skin",
                           "-p", f"model_path:={bad}"], capture_output=True, text=True, timeout=120)  # fmt: skip
    assert node.returncode == 2 and str(bad) in node.stderr and "Traceback" not in node.stderr, node.stderr
