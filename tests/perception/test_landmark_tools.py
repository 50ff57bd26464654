"""rps-train-elm --front-end landmarks and rps-eval-gestures on the landmark front end, end to
end, with damaged model files as users meet them."""

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rosutil import ros_context
from rps_common.ros_params import ParameterValueError
from rps_perception.classifier import default_model_path
from rps_perception.gesture_node import GestureNode
from rps_perception.hand_landmarker import HandLandmarker
from rps_perception.landmark_classifier import default_landmark_model_path, load_landmark_model
from rps_perception.landmark_training import shipped_training_set
from rps_tutor_sim.hand_renderer import render_scene, scene_rng

from rps_perception import eval_gestures, train_elm

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


@pytest.fixture(scope="module")
def teaching_folder(tmp_path_factory):
    """What a person's teaching phase might give: real open hands, portraits, and rendered rock
    and scissors frames in which the landmarker finds a hand (8 of each)."""
    root = tmp_path_factory.mktemp("taught")
    shutil.copytree(PHOTOS / "paper", root / "paper")
    (root / "none").mkdir()
    for name in ("227943776_1.jpg", "230501201_1.jpg"):
        shutil.copy(PHOTOS / "none" / name, root / "none" / name)
    finder = HandLandmarker()
    for label in ("rock", "scissors"):
        (root / label).mkdir()
        kept, i = 0, 0
        while kept < 8:
            img = render_scene(label, scene_rng(777, i)).image
            i += 1
            if finder.find(img) is not None:
                cv2.imwrite(str(root / label / f"{i:03d}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
                kept += 1
    return root


def last_json(text: str) -> dict:
    return json.loads([line for line in text.splitlines() if line.startswith("{")][-1])


def test_a_person_s_frames_train_a_landmark_model_in_well_under_a_second(teaching_folder, tmp_path, capsys):
    out = tmp_path / "mine.npz"
    argv = ["--front-end", "landmarks", "--data", str(teaching_folder), "--out", str(out), "--quiet",
            "--holdout", "0.25"]  # fmt: skip
    assert train_elm.main(argv) == 0
    report = last_json(capsys.readouterr().out)
    no_hand = sum(report["no_hand_in_training_frames"].values())
    assert report["frames"] == 26 and 4 <= report["held_out"] <= 8
    assert report["train"] + no_hand + report["held_out"] == 26
    assert report["fit_s"] < 1.0  # measured by the tool, on this folder's frames alone
    assert report["no_hand_in_training_frames"].get("none", 0) >= 1  # a portrait has no hand to learn
    model = load_landmark_model(out)
    # the portraits have no hand, so no "none" class: no hand and low margins are what read as none
    assert model.meta["front_end"] == "landmarks" and model.classes_.tolist() == ["rock", "paper", "scissors"]
    assert eval_gestures.main(["--data", str(teaching_folder), "--model", str(out), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["n"] == 26 and result["accuracy"] > 0.8  # mostly frames it was fitted on


def test_beside_the_shipped_hands(teaching_folder, tmp_path, capsys):
    shipped_points, shipped_labels = shipped_training_set()
    assert len(shipped_points) == len(shipped_labels) > 8000 and set(shipped_labels) == {"rock", "paper",
                                                                                        "scissors", "none"}
    out = tmp_path / "beside.npz"
    argv = ["--front-end", "landmarks", "--data", str(teaching_folder), "--beside-shipped", "--out", str(out),
            "--quiet", "--holdout", "0"]  # fmt: skip
    assert train_elm.main(argv) == 0
    report = last_json(capsys.readouterr().out)
    assert report["train"] > len(shipped_points) and report["held_out"] == 0


def test_nothing_to_train_on_and_skin_options_on_landmarks_are_refused(tmp_path):
    with pytest.raises(SystemExit):
        train_elm.main(["--front-end", "landmarks", "--out", str(tmp_path / "m.npz")])
    with pytest.raises(SystemExit):
        eval_gestures.main(["--data", str(PHOTOS), "--no-retry"])


def damaged_models(tmp_path: Path) -> dict[str, Path]:
    good = default_landmark_model_path().read_bytes()
    files = {"empty": b"", "truncated": good[: len(good) // 2],
             "random": np.random.default_rng(0).bytes(4096)}  # fmt: skip
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x55  # inside a compressed member: a bad CRC or a bad stream
    files["bit-flipped"] = bytes(flipped)
    paths = {}
    for name, data in files.items():
        paths[name] = tmp_path / f"{name}.npz"
        paths[name].write_bytes(data)
    return paths


def test_damaged_model_files_get_one_line_naming_them_and_exit_code_2(tmp_path, capsys):
    for name, path in damaged_models(tmp_path).items():
        assert eval_gestures.main(["--data", str(PHOTOS), "--model", str(path)]) == 2, name
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and str(path) in err, (name, err)
        assert eval_gestures.main(["--data", str(PHOTOS), "--model", str(path), "--front-end", "skin"]) == 2, name
        assert str(path) in capsys.readouterr().err


def test_a_skin_model_given_to_the_landmark_front_end_says_so(capsys):
    assert eval_gestures.main(["--data", str(PHOTOS), "--model", str(default_model_path())]) == 2
    assert "'skin' front end" in capsys.readouterr().err


@pytest.mark.parametrize("front_end", ["landmarks", "skin"])
def test_the_gesture_node_refuses_a_damaged_model_naming_the_parameter(tmp_path, front_end):
    for path in damaged_models(tmp_path).values():
        with ros_context() as (ctx, _):
            with pytest.raises(ParameterValueError, match=f"model_path.*{path.name}"):
                GestureNode(context=ctx, parameter_overrides=[Parameter("front_end", value=front_end),
                                                              Parameter("model_path", value=str(path))])  # fmt: skip


@pytest.mark.parametrize("track", [False, True])
def test_frames_of_any_size_get_an_answer_and_other_arrays_a_clear_error(track):
    from rps_perception.landmark_classifier import LandmarkClassifier

    clf = LandmarkClassifier(track=track)
    for shape in [(0, 0, 3), (1, 1, 3), (2, 3000, 3), (3000, 2, 3), (1080, 1920, 3)]:
        for value in (0, 255):
            assert clf.classify(np.full(shape, value, np.uint8)).label == "none"
    for bad in (np.zeros((240, 320), np.uint8), np.zeros((240, 320, 3), np.uint16), np.zeros((240, 320, 4), np.uint8)):
        with pytest.raises(ValueError, match=r"\(H, W, 3\) uint8 rgb frame, got shape"):
            clf.classify(bad)


def test_the_gesture_node_takes_a_new_model_while_running_and_refuses_a_bad_one(teaching_folder, tmp_path):
    out = tmp_path / "mine.npz"
    assert train_elm.main(["--front-end", "landmarks", "--data", str(teaching_folder), "--out", str(out),
                           "--quiet", "--holdout", "0"]) == 0  # fmt: skip
    with ros_context() as (ctx, _):
        node = GestureNode(context=ctx)
        shipped = node.classifier
        bad = node.set_parameters([Parameter("model_path", value=str(default_model_path()))])[0]
        assert not bad.successful and "'skin' front end" in bad.reason and node.classifier is shipped
        assert node.set_parameters([Parameter("model_path", value=str(out))])[0].successful
        assert node.classifier is not shipped and node.classifier.classes == ["rock", "paper", "scissors"]
        node.destroy_node()
