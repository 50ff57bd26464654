"""The hand landmarker, step by step as MediaPipe's graphs have it, and on real photos."""

import shutil
from pathlib import Path

import numpy as np
import pytest
from rps_perception.dataset import read_rgb
from rps_perception.hand_landmarker import (
    HandLandmarker,
    choose_hand,
    crop_region,
    landmarks_region,
    project_landmarks,
    region_matrix,
)
from rps_perception.landmark_models import (
    LANDMARK_MODEL,
    PALM_MODEL,
    LandmarkModelError,
    TfliteModel,
    check_model_file,
    expected_sha256,
    models_dir,
)
from rps_perception.palm_detection import (
    ANCHORS,
    HandRegion,
    Palm,
    decode_palms,
    letterbox,
    palm_region,
    rotation_of,
    weighted_nms,
)

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


@pytest.fixture(scope="module")
def landmarker():
    return HandLandmarker()


def test_ssd_anchors_are_the_palm_graphs_2016():
    assert ANCHORS.shape == (2016, 2)
    # stride 8: a 24 x 24 map, 2 anchors a cell; strides 16 x 3 share a 12 x 12 map, 6 a cell
    assert np.allclose(ANCHORS[0], [0.5 / 24, 0.5 / 24]) and np.allclose(ANCHORS[1], ANCHORS[0])
    assert np.allclose(ANCHORS[1152], [0.5 / 12, 0.5 / 12]) and np.allclose(ANCHORS[1152:1158], ANCHORS[1152])
    assert np.allclose(ANCHORS[-1], [11.5 / 12, 11.5 / 12])


def test_letterbox_centres_the_frame_and_maps_back():
    rgb = np.full((240, 320, 3), 200, np.uint8)
    tensor, box = letterbox(rgb)
    assert tensor.shape == (1, 192, 192, 3) and tensor.dtype == np.float32
    assert box.scale == pytest.approx(0.6) and box.dx == 0 and box.dy == pytest.approx(24)
    assert tensor[0, 10, 96].max() == 0 and tensor[0, 96, 96].min() == pytest.approx(200 / 255, abs=1e-6)
    assert np.allclose(box.to_frame(np.array([96.0, 96.0])), [160, 120])


def test_decoding_puts_a_box_at_its_anchor_plus_offsets_and_drops_low_scores():
    raw = np.zeros((2016, 18), np.float32)
    scores = np.full(2016, -10.0, np.float32)
    k = 1152 + 6 * 13  # a 16-stride anchor: cell (1, 1) -> centre (1.5 / 12, 1.5 / 12) of 192
    scores[k] = 3.0
    raw[k, :4] = [4.0, -2.0, 30.0, 40.0]
    raw[k, 4:6] = [1.0, 1.0]
    s, boxes, kps = decode_palms(raw, scores)
    centre = 1.5 / 12 * 192
    assert s == pytest.approx([1 / (1 + np.exp(-3.0))])
    assert np.allclose(boxes[0], [centre + 4, centre - 2, 30, 40]) and np.allclose(kps[0, 0], [centre + 1] * 2)


def test_weighted_nms_merges_overlapping_boxes_by_score_and_keeps_separate_ones():
    scores = np.array([0.9, 0.6, 0.8])
    boxes = np.array([[50, 50, 20, 20], [52, 50, 20, 20], [150, 150, 20, 20]], float)
    kps = np.zeros((3, 7, 2))
    kps[1] += 10
    out = weighted_nms(scores, boxes, kps)
    assert [round(s, 2) for s, _, _ in out] == [0.9, 0.8]
    assert out[0][1][0] == pytest.approx((50 * 0.9 + 52 * 0.6) / 1.5)
    assert out[0][2][0, 0] == pytest.approx(10 * 0.6 / 1.5) and np.allclose(out[1][1], boxes[2])


def test_the_region_turns_the_wrist_to_knuckle_direction_upright():
    wrist, up, right = np.array([100.0, 100.0]), np.array([100.0, 50.0]), np.array([150.0, 100.0])
    assert rotation_of(wrist, up) == pytest.approx(0.0)
    assert rotation_of(wrist, right) == pytest.approx(np.pi / 2)
    kps = np.zeros((7, 2))
    kps[0], kps[2] = wrist, right
    region = palm_region(Palm(0.9, np.array([120.0, 100.0, 40.0, 40.0]), kps))
    # scaled 2.6 and shifted half a box toward the fingers (along the hand, here +x)
    assert region.size == pytest.approx(104) and region.cx == pytest.approx(140) and region.cy == pytest.approx(100)


def test_crop_and_projection_are_inverse_maps():
    region = HandRegion(160.0, 120.0, 100.0, 0.6)
    m = region_matrix(region)
    crop_points = np.array([[0.0, 0.0, 0.0], [112.0, 112.0, 5.0], [224.0, 30.0, -3.0]])
    frame = project_landmarks(crop_points.ravel().tolist() + [0.0] * 54, region)[:3]
    assert np.allclose(frame[1, :2], [160, 120])  # the crop's centre is the region's
    assert np.allclose(frame[:, :2], crop_points[:, :2] @ m[:, :2].T + m[:, 2])
    assert frame[1, 2] == pytest.approx(5 * 100 / 224)
    rgb = np.zeros((240, 320, 3), np.uint8)
    rgb[115:125, 155:165] = 255  # a white square at the region's centre lands at the crop's
    crop = crop_region(rgb, region)
    assert crop.shape == (1, 224, 224, 3) and crop[0, 112, 112].min() == 1.0 and crop[0, 5, 5].max() == 0.0


def test_the_shipped_models_are_checked_against_their_hashes(tmp_path):
    for name in (PALM_MODEL, LANDMARK_MODEL):
        assert check_model_file(models_dir() / name, expected_sha256(name))
    changed = tmp_path / PALM_MODEL
    shutil.copy(models_dir() / PALM_MODEL, changed)
    data = bytearray(changed.read_bytes())
    data[1000] ^= 0xFF
    changed.write_bytes(bytes(data))
    with pytest.raises(LandmarkModelError, match=f"{changed}.*expected {expected_sha256(PALM_MODEL)}"):
        TfliteModel.load(changed, expected_sha256(PALM_MODEL))
    with pytest.raises(LandmarkModelError, match="missing"):
        TfliteModel.load(tmp_path / "nope.tflite", expected_sha256(PALM_MODEL))
    (tmp_path / "junk.tflite").write_bytes(b"not a model")
    with pytest.raises(LandmarkModelError, match="cannot be loaded"):
        TfliteModel.load(tmp_path / "junk.tflite")


UPRIGHT = PHOTOS / "paper" / "Back_Projection_Theory0.jpg"  # an open hand, fingers up, 200 x 200


def test_an_open_hand_gives_21_landmarks_on_it_and_a_portrait_none(landmarker):
    rgb = read_rgb(UPRIGHT)
    hand = landmarker.find(rgb)
    assert hand is not None and hand.presence > 0.9 and hand.points.shape == (21, 3)
    assert (hand.points[:, :2] > 0).all() and (hand.points[:, :2] < 200).all()
    tips, wrist = hand.points[[8, 12, 16, 20], 1], hand.points[0, 1]
    assert (tips < wrist - 80).all()  # an upright open hand: every fingertip far above the wrist
    assert landmarker.find(read_rgb(PHOTOS / "none" / "230501201_1.jpg")) is None


def test_video_tracking_runs_the_palm_detector_only_when_the_hand_is_lost(landmarker):
    rgb = read_rgb(PHOTOS / "paper" / "handSrc.jpg")
    landmarker.reset()
    before = landmarker.palm_runs
    hands = [landmarker.track(rgb) for _ in range(5)]
    assert all(h is not None for h in hands) and landmarker.palm_runs - before == 1
    assert np.abs(hands[-1].points - landmarker.find(rgb).points)[:, :2].max() < 15  # px, frame 640 wide
    assert landmarker.track(np.zeros_like(rgb)) is None  # lost: the detector runs and finds nothing
    assert landmarker.palm_runs - before == 3  # find() above, and the blank frame
    assert landmarker.track(rgb) is not None and landmarker.palm_runs - before == 4


def test_the_next_region_of_upright_landmarks_is_upright_and_around_them(landmarker):
    hand = landmarker.find(read_rgb(UPRIGHT))
    region = landmarks_region(hand.points)
    assert abs(region.rotation) < 0.5
    lo, hi = hand.points[:, :2].min(0), hand.points[:, :2].max(0)
    assert lo[0] < region.cx < hi[0] and region.size > (hi - lo).max()


def test_of_two_hands_the_largest_plays_and_of_equals_the_one_nearest_the_centre(landmarker):
    from dataclasses import replace

    hand = landmarker.find(read_rgb(UPRIGHT))
    near = replace(hand, points=hand.points - [*hand.points[:, :2].mean(0), 0] + [320, 240, 0])
    far = replace(hand, points=hand.points + [200, 0, 0])
    small = replace(near, region=replace(hand.region, size=hand.region.size / 2))
    assert choose_hand([far, near], 640, 480) is near
    assert choose_hand([small, far], 640, 480) is far
    assert choose_hand([], 640, 480) is None
