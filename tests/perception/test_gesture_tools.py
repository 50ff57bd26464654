"""rps-train-elm and rps-eval-gestures of the skin front end end to end on a small rendered
folder and on photos of the kinds users bring (JPEG, other sizes, grey, 16-bit, an unreadable
file); the landmark front end's are in test_landmark_tools.py."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from rps_perception.committee import ELMCommittee, load_model
from rps_perception.elm import ExtremeLearningMachine
from rps_tutor_sim.render_hands import render_dataset

from rps_perception import eval_gestures, train_elm

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


def eval_skin(argv: list[str]) -> int:
    """rps-eval-gestures of the skin front end (what this file's models are; landmarks is the default)."""
    return eval_gestures.main(["--front-end", "skin", *argv])


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    root = tmp_path_factory.mktemp("hands")
    render_dataset(root, 160, seed=31, workers=1, quiet=True)
    return root


def test_train_then_evaluate_a_folder(rendered, tmp_path, capsys):
    out = tmp_path / "m.npz"
    argv = ["--data", str(rendered), "--out", str(out), "--hidden", "300,200,150", "--quiet", "--workers", "1"]
    rc = train_elm.main(argv)
    assert rc == 0 and out.is_file() and out.with_suffix(".confusion.png").is_file()
    printed = capsys.readouterr().out
    report = json.loads([line for line in printed.splitlines() if line.startswith("{")][-1])
    assert report["images"] == 160 and report["held_out"] == 32 and 0.0 <= report["accuracy"] <= 1.0
    model = load_model(out)
    assert isinstance(model, ELMCommittee) and [m.n_hidden for m in model.members] == [300, 200, 150]
    assert [m.n_components for m in model.members] == [None, 64, 64]  # the defaults of the groups
    assert model.classes_.tolist() == ["rock", "paper", "scissors", "none"]

    sheet = tmp_path / "errors.png"
    argv = ["--data", str(rendered), "--model", str(out), "--json", "--errors", str(sheet)]
    assert eval_skin(argv) == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res) >= {"accuracy", "per_class", "confusion", "ms_per_frame"}
    assert res["n"] == 160 and np.array(res["confusion"]).sum() == 160
    assert res["accuracy"] > 0.4  # trained on these very frames: far above chance (0.25)
    # the contact sheet holds every misread image (up to 48), 8 to a row of 320x240 tiles
    wrong = round((1 - res["accuracy"]) * 160)
    img = cv2.imread(str(sheet))
    assert img is not None and img.shape[1] == 320 * min(8, max(wrong, 1))
    assert img.shape[0] == 240 * max(1, -(-min(wrong, 48) // 8))


def test_a_feature_cache_skips_the_extraction_of_unchanged_images(rendered, tmp_path, monkeypatch, capsys):
    import os

    from rps_perception import feature_cache, training

    cache = tmp_path / "features.npz"
    base = ["--data", str(rendered), "--hidden", "120,80,60", "--quiet", "--workers", "1", "--cache", str(cache)]
    extracted = []
    real = training.extract
    monkeypatch.setattr(training, "extract", lambda items, *a: extracted.append(len(items)) or real(items, *a))

    def train(name):
        extracted.clear()
        assert train_elm.main([*base, "--out", str(tmp_path / name)]) == 0
        return load_model(tmp_path / name), capsys.readouterr()

    first, out = train("a.npz")
    assert extracted == [160] and cache.is_file() and "0 images from" in out.out
    again, out = train("b.npz")  # nothing extracted, the same model
    assert extracted == [] and "160 images from" in out.out
    x = np.random.default_rng(0).normal(size=(5, first.n_features_in_)).astype(np.float32)
    assert np.array_equal(first.decision_function(x), again.decision_function(x))
    image = sorted((rendered / "paper").glob("*.png"))[0]  # a changed image is extracted again, alone
    os.utime(image, ns=(image.stat().st_atime_ns, image.stat().st_mtime_ns + 10**9))
    train("c.npz")
    assert extracted == [1]
    monkeypatch.setattr(feature_cache, "fingerprint", lambda: "other feature code")
    _, out = train("d.npz")
    assert extracted == [160] and "other feature code" in out.err
    cache.write_bytes(b"not a zip file")  # a spoiled cache is rebuilt, not fatal
    _, out = train("e.npz")
    assert extracted == [160] and "unreadable" in out.err and feature_cache.load(cache)
    monkeypatch.setattr(feature_cache, "fingerprint", lambda: None)  # no source to fingerprint: no cache
    _, out = train("f.npz")
    assert extracted == [160] and "not used" in out.err


def test_training_options_are_checked(rendered, tmp_path, capsys):
    with pytest.raises(SystemExit):
        train_elm.main(["--data", str(rendered), "--out", str(tmp_path / "m.npz"), "--balance", "2"])
    assert "--balance" in capsys.readouterr().err
    for bad in (["--hidden", "300"], ["--hidden", "a,b"], ["--components", "0,-1,0"]):  # three groups: three values
        with pytest.raises(SystemExit):
            train_elm.main(["--data", str(rendered), "--out", str(tmp_path / "m.npz"), *bad])
        assert bad[0] in capsys.readouterr().err
    out = tmp_path / "single.npz"
    argv = ["--data", str(rendered), "--out", str(out), "--groups", "all", "--hidden", "150", "--quiet"]
    assert train_elm.main([*argv, "--workers", "1", "--components", "0"]) == 0
    single = load_model(out).members
    assert len(single) == 1 and single[0].n_hidden == 150 and single[0].n_components is None
    with pytest.raises(SystemExit) as exit_:
        train_elm.main(["--data", str(tmp_path / "nope"), "--out", str(tmp_path / "m.npz")])
    assert exit_.value.code == 2 and "nope: no such file or folder" in capsys.readouterr().err


def test_evaluate_photos_of_any_format_and_size(rendered, tmp_path, capsys):
    """Photos come as JPEG, in other sizes and aspect ratios, grey or 16-bit; a broken file is
    counted as unreadable and the rest are still scored."""
    src = sorted((rendered / "paper").glob("*.png"))[:4]
    folder = tmp_path / "photos" / "paper"
    folder.mkdir(parents=True)
    imgs = [cv2.imread(str(p)) for p in src]
    big = cv2.resize(imgs[0], (1280, 960), interpolation=cv2.INTER_CUBIC)
    cv2.imwrite(str(folder / "a.jpg"), big, [cv2.IMWRITE_JPEG_QUALITY, 90])
    cv2.imwrite(str(folder / "b.png"), cv2.resize(imgs[1], (480, 640)))  # portrait
    cv2.imwrite(str(folder / "c.png"), cv2.cvtColor(imgs[2], cv2.COLOR_BGR2GRAY))
    cv2.imwrite(str(folder / "d.png"), imgs[3].astype(np.uint16) * 257)
    (folder / "e.jpg").write_bytes(b"\xff\xd8 not really a jpeg")
    assert eval_skin(["--data", str(tmp_path / "photos"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n"] == 4 and res["unreadable"] == 1 and res["classes"] == ["paper"]


def test_the_hand_over_none_margin_moves_frames_between_none_and_the_hands(rendered, capsys):
    counts = {}
    for margin in ("-5", "-0.1", "5"):
        assert eval_skin(["--data", str(rendered), "--json", "--min-margin", margin]) == 0
        conf = np.array(json.loads(capsys.readouterr().out)["confusion"])
        counts[margin] = conf[:, 3].sum()  # frames read as none
    # a margin no score reaches calls every frame none; one every candidate beats leaves only
    # the frames without any candidate
    assert counts["5"] == 160
    assert counts["-5"] < counts["-0.1"] < counts["5"]


def test_retries_only_turn_frames_read_as_none_into_hands(rendered, capsys):
    conf = {}
    for flag in ([], ["--no-retry"]):  # no second look at a weak colour part: that may change a hand
        assert eval_skin(["--data", str(rendered), "--json", "--part-relook-margin", "0", *flag]) == 0
        conf[bool(flag)] = np.array(json.loads(capsys.readouterr().out)["confusion"])
    one, retried = conf[True], conf[False]
    assert (retried[:, :3] >= one[:, :3]).all()  # a hand read on the first look stays that hand
    assert (retried.sum(axis=1) == one.sum(axis=1)).all() and (retried[:, 3] <= one[:, 3]).all()
    assert retried[:3, 3].sum() < one[:3, 3].sum()  # and some hands missed on the first look are found


def test_frames_are_classified_on_one_blas_thread_and_the_limit_is_lifted_after(rendered, monkeypatch, capsys):
    from threadpoolctl import threadpool_info

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen = []
    real = eval_gestures.evaluate_folder
    monkeypatch.setattr(eval_gestures, "evaluate_folder", lambda *a: seen.append(blas_threads()) or real(*a))
    before = blas_threads()
    assert eval_skin(["--data", str(rendered), "--json"]) == 0
    assert seen == [{1}] and blas_threads() == before
    assert json.loads(capsys.readouterr().out)["n"] == 160


def test_a_model_of_another_feature_version_is_refused_clearly(rendered, tmp_path, capsys):
    rng = np.random.default_rng(0)
    old = ExtremeLearningMachine(20).fit(rng.normal(size=(40, 10)), rng.choice(["rock", "none"], 40))
    path = old.save(tmp_path / "old.npz")
    assert eval_skin(["--data", str(rendered), "--model", str(path)]) == 2
    err = capsys.readouterr().err
    assert "expects 10 features" in err and "retrain" in err


def test_phone_photos_are_turned_by_their_exif_orientation(tmp_path):
    from PIL import Image
    from rps_perception.dataset import read_rgb

    landscape = np.zeros((40, 80, 3), np.uint8)
    landscape[:, :20] = 255  # a white band at the left of the stored pixels
    img = Image.fromarray(landscape)
    exif = img.getexif()
    exif[0x0112] = 6  # "turn 90 degrees clockwise to display", as phones write it
    img.save(tmp_path / "phone.jpg", exif=exif)
    shown = read_rgb(tmp_path / "phone.jpg")
    assert shown.shape == (80, 40, 3)  # portrait, as displayed
    assert shown[:15].mean() > 200 and shown[25:].mean() < 60  # the band is now at the top


def test_a_frame_from_farther_away_is_the_same_frame_shrunk_about_its_centre():
    from rps_perception.dataset import farther

    frame = np.zeros((240, 320, 3), np.uint8)
    frame[80:160, 120:200] = 200  # an 80 px square in the middle
    half = farther(frame, 0.5)
    assert half.shape == frame.shape
    ys, xs = np.nonzero(half[..., 0] > 100)
    assert (ys.min(), ys.max(), xs.min(), xs.max()) == (100, 139, 140, 179)  # 40 px, same centre
    assert np.array_equal(farther(frame, 1.0), frame)
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match="scale"):
            farther(frame, bad)


def test_heic_phone_photos_are_read_upright_and_scored(tmp_path, capsys):
    """iPhones save HEIC: read through pillow-heif, turned as the file says, scored like a JPEG."""
    import pillow_heif
    from PIL import Image
    from rps_perception.dataset import list_images, read_rgb

    pillow_heif.register_heif_opener()  # for writing them here
    landscape = np.zeros((40, 80, 3), np.uint8)
    landscape[:, :20] = 255  # a white band at the left of the stored pixels
    img = Image.fromarray(landscape)
    exif = img.getexif()
    exif[0x0112] = 6  # "turn 90 degrees clockwise to display"
    img.save(tmp_path / "phone.heic", exif=exif.tobytes(), quality=95)
    shown = read_rgb(tmp_path / "phone.heic")
    assert shown.shape == (80, 40, 3) and shown[:15].mean() > 200 and shown[25:].mean() < 60

    real = PHOTOS / "paper" / "handSrc.jpg"
    folder = tmp_path / "photos" / "paper"
    folder.mkdir(parents=True)
    Image.open(real).save(folder / "hand.HEIC", quality=90)
    (folder / "broken.heif").write_bytes(b"not a heif file")
    assert [p.name for p, _ in list_images(tmp_path / "photos")] == ["broken.heif", "hand.HEIC"]
    assert eval_skin(["--data", str(tmp_path / "photos"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n"] == 1 and res["unreadable"] == 1 and res["accuracy"] == 1.0


def test_without_pillow_heif_a_heic_photo_says_what_to_install(tmp_path, monkeypatch):
    import sys

    from rps_perception.dataset import DatasetError, read_rgb

    (tmp_path / "x.heic").write_bytes(b"")
    monkeypatch.setitem(sys.modules, "pillow_heif", None)  # as if not installed
    with pytest.raises(DatasetError, match="needs pillow-heif"):
        read_rgb(tmp_path / "x.heic")


def test_masks_label_the_regions_of_rendered_frames(tmp_path):
    from rps_perception.dataset import list_images

    from rps_perception import training

    root = tmp_path / "masked"
    render_dataset(root, 24, seed=32, workers=1, quiet=True, masks=True)
    assert len(list(root.glob("masks/paper/*.png"))) == 6
    items = list_images(root)
    assert len(items) == 24  # the masks folder is not taken for a class
    samples = training.extract(items, workers=1)
    for s in samples:
        assert (s.ious is None) == (s.label == "none")
        if s.ious is not None:
            assert s.ious.shape == (len(s.feats),) and np.all((s.ious >= 0) & (s.ious <= 1))
    assert max(s.ious.max() for s in samples if s.ious is not None and len(s.ious)) > 0.5
    # the hand is the region the mask says, and it does not move between rounds
    masked = [s for s in samples if s.ious is not None and len(s.ious) and s.ious.max() > 0.5]
    assert all(training._masked_choice(s) == int(np.argmax(s.ious)) for s in masked)
    small = [training.MemberSpec(s.name, s.start, s.stop, 100, s.n_components) for s in training.COMMITTEE]
    model = training.fit(samples, small)
    assert model.classes_.tolist() == ["rock", "paper", "scissors", "none"]
    # without masks the same images train by multiple instances, and the result differs
    plain = training.fit([training.Sample(s.path, s.label, s.feats, s.boxes) for s in samples], small)
    x = np.concatenate([s.feats for s in samples if len(s.feats)])
    assert not np.allclose(model.decision_function(x), plain.decision_function(x))
    # with a mask, what is left to choose is which of its two palms a hand on its forearm is read
    # about; without the other palms, nothing is, and one round is all it takes
    assert any(len(training._choice_pool(s)) == 2 for s in masked)
    assert all(s.alt_of[training._masked_choice(s)] < 0 for s in masked)  # its own palm to start with
    assert model.meta["rounds"] == training.ROUNDS and plain.meta["rounds"] == training.ROUNDS
    own = [training.Sample(s.path, s.label, s.feats[s.alt_of < 0], s.boxes[s.alt_of < 0],
                           None if s.ious is None else s.ious[s.alt_of < 0]) for s in samples]  # fmt: skip
    assert training.fit(own, small).meta["rounds"] == 1
    # the rounds before the last chose with fewer units; the model is the full committee, joint
    for m in (model, plain):
        assert [e.n_hidden for e in m.members] == [100, 100, 100] and m.joint_weights_ is not None


def test_a_masked_hand_is_chosen_between_its_own_palm_and_its_other_palm():
    from rps_perception import training

    feats, boxes = np.zeros((4, 3)), np.zeros((4, 4))
    alt_of = np.array([-1, -1, 0, 1])  # rows 2 and 3: the other palms of candidates 0 and 1
    s = training.Sample("a.png", "rock", feats, boxes, np.array([0.2, 0.7, 0.2, 0.7]), alt_of)
    assert training._masked_choice(s) == 1 and training._choice_pool(s).tolist() == [1, 3]
    # the other palm has its candidate's IoU, but the hand starts about its own palm
    s.ious = np.array([0.2, 0.7, 0.2, 0.9])
    assert training._masked_choice(s) == 1
    s.ious = np.array([0.2, 0.3, 0.2, 0.3])  # nothing overlaps the hand enough
    assert training._masked_choice(s) is None and training._choice_pool(s).size == 0
    plain = training.Sample("a.png", "rock", feats, boxes)  # no mask: any row can be the hand
    assert training._choice_pool(plain).tolist() == [0, 1, 2, 3]
    masked_old = training.Sample("a.png", "rock", feats[:2], boxes[:2], np.array([0.7, 0.1]))  # no other palms
    assert training._choice_pool(masked_old).tolist() == [0]


def test_example_weights_scale_their_class_and_leave_unweighted_fits_as_they_were():
    from rps_perception import training

    y = np.array(["rock", "rock", "rock", "none"])
    plain = training.class_weights(y, 0.7)
    assert np.array_equal(training.class_weights(y, 0.7, np.ones(4)), plain)
    w = training.class_weights(y, 1.0, np.array([1.0, 1.0, 4.0, 1.0]))
    # a class's frequency is its weights' sum (6 for rock), and each example keeps its own weight
    assert np.allclose(w, [1 / 6, 1 / 6, 4 / 6, 1.0])
    assert np.isclose(w[:3].sum(), w[3])  # balance 1: rock and none count the same in total


def test_the_heavier_folder_wins_where_two_folders_disagree():
    """Two sets of images with the same features but other labels: the weighted one decides."""
    from rps_perception.features import N_FEATURES

    from rps_perception import training

    rng = np.random.default_rng(7)
    centre = rng.normal(size=N_FEATURES)

    def images(label: str, weight: float, n: int = 30) -> list:
        return [training.Sample(f"{label}{i}.png", label, (centre + 0.05 * rng.normal(size=N_FEATURES))[None],
                                np.zeros((1, 4)), np.ones(1), weight=weight) for i in range(n)]  # fmt: skip

    none = [training.Sample(f"n{i}.png", "none", rng.normal(size=(1, N_FEATURES)), np.zeros((1, 4)))
            for i in range(40)]  # fmt: skip
    small = [training.MemberSpec(s.name, s.start, s.stop, 60, s.n_components) for s in training.COMMITTEE]
    probe = centre[None].astype(np.float32)
    picked = []
    for w_rock, w_paper in ((5.0, 1.0), (1.0, 5.0)):
        model = training.fit(images("rock", w_rock) + images("paper", w_paper) + none, small)
        picked.append(model.classes_[np.argmax(model.decision_function(probe))])
    assert picked == ["rock", "paper"]


def test_training_on_two_folders_holds_out_from_each_and_weighs_them(rendered, tmp_path, capsys):
    second = tmp_path / "photos"
    render_dataset(second, 40, seed=33, workers=1, quiet=True)
    out = tmp_path / "two.npz"
    argv = ["--data", str(rendered), "--data", str(second), "--weights", "1,3", "--out", str(out),
            "--hidden", "120,100,100", "--quiet", "--workers", "1"]  # fmt: skip
    assert train_elm.main(argv) == 0
    printed = capsys.readouterr().out
    report = json.loads([line for line in printed.splitlines() if line.startswith("{")][-1])
    assert report["images"] == 200 and report["held_out"] == 40  # 32 of the first folder, 8 of the second
    assert {k: v["n"] for k, v in report["per_folder"].items()} == {str(rendered): 32, str(second): 8}
    assert f"{second}: held-out accuracy" in printed
    meta = load_model(out).meta
    assert meta["data"] == [str(rendered), str(second)] and meta["weights"] == [1.0, 3.0]
    for bad in ("1", "1,0", "1,x", "1,nan"):
        with pytest.raises(SystemExit):
            train_elm.main(["--data", str(rendered), "--data", str(second), "--weights", bad, "--out", str(out)])
        assert "--weights" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # the same images twice would be held out and trained on at once
        train_elm.main(["--data", str(rendered), "--data", str(rendered), "--out", str(out), "--quiet"])
    assert "more than one --data folder" in capsys.readouterr().err


def test_hands_only_reads_every_frame_of_a_hand_as_its_clearest_hand(rendered, tmp_path, capsys):
    hands = tmp_path / "moves"
    hands.mkdir()
    for c in ("rock", "paper", "scissors"):
        (hands / c).symlink_to(rendered / c, target_is_directory=True)
    res = {}
    for flag in ([], ["--hands-only"]):
        assert eval_skin(["--data", str(hands), "--json", *flag]) == 0
        res[bool(flag)] = json.loads(capsys.readouterr().out)
    free, forced = res[False], res[True]
    assert forced["hands_only"] and not free["hands_only"] and forced["n"] == free["n"] == 120
    conf_free, conf_forced = np.array(free["confusion"]), np.array(forced["confusion"])
    assert free["predicted_classes"][-1] == "none" and conf_free[:, 3].sum() > 0  # some hands missed
    # a frame read as a hand keeps its answer; those read as none now get their clearest hand
    assert (conf_forced[:, :3] >= conf_free[:, :3]).all() and forced["accuracy"] > free["accuracy"]
    missed = conf_forced[:, 3].sum() if forced["predicted_classes"][-1:] == ["none"] else 0
    assert missed < conf_free[:, 3].sum()  # none is left only to frames without any candidate
    assert eval_skin(["--data", str(rendered), "--hands-only"]) == 2  # none/ has images
    assert "--hands-only" in capsys.readouterr().err


def test_against_reads_every_image_with_a_second_model_and_tests_the_difference(rendered, tmp_path, capsys):
    small = tmp_path / "small.npz"
    argv = ["--data", str(rendered), "--out", str(small), "--hidden", "200,100,100", "--quiet", "--workers", "1"]
    assert train_elm.main(argv) == 0
    capsys.readouterr()
    assert eval_skin(["--data", str(rendered), "--json", "--against", "shipped"]) == 0
    same = json.loads(capsys.readouterr().out)
    assert same["against"]["accuracy"] == same["accuracy"] and same["against"]["confusion"] == same["confusion"]
    assert (same["against"]["gains"], same["against"]["losses"], same["against"]["p_value"]) == (0, 0, 1.0)

    assert eval_skin(["--data", str(rendered), "--json", "--model", str(small), "--against", "shipped"]) == 0
    res = json.loads(capsys.readouterr().out)
    other, n = res["against"], res["n"]
    assert other["n"] == n == 160 and other["accuracy"] == same["accuracy"]  # the shipped model's own reading
    assert other["gains"] + other["losses"] > 0  # a 400-unit model trained on 128 frames reads some differently
    assert res["accuracy"] - other["accuracy"] == pytest.approx((other["gains"] - other["losses"]) / n)
    assert 0.0 < other["p_value"] <= 1.0

    assert eval_skin(["--data", str(rendered), "--model", str(small), "--against", "shipped"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("against shipped: accuracy") and f"{other['gains']} images only this model" in line
    assert "McNemar p = " in line
    assert eval_skin(["--data", str(rendered), "--against", str(tmp_path / "missing.npz")]) == 2
    assert "missing.npz" in capsys.readouterr().err
