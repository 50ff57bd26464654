"""Skin filter, hand finder, features, ELM, debouncer, data-set tools (no ROS)."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from rps_perception.classifier import GestureClassifier, default_model_path
from rps_perception.dataset import CASTS, DatasetError, dimmer, fit_to_camera, list_images, read_rgb, tinted
from rps_perception.elm import ExtremeLearningMachine, ModelFileError
from rps_perception.features import N_FEATURES, candidate_features
from rps_perception.hand_finder import find_candidates
from rps_perception.skin_filter import SkinFilterParams, clean_mask, filtered_mask, skin_mask
from rps_perception.stability import GestureDebouncer
from rps_tutor_sim.hand_renderer import SKIN_TONES, render_scene, scene_rng

BLUE = (40, 60, 200)


def canvas(colour=BLUE, shape=(240, 320)):
    img = np.zeros((*shape, 3), np.uint8)
    img[:] = colour
    return img


@pytest.mark.parametrize("tone", [SKIN_TONES[0], SKIN_TONES[4], SKIN_TONES[-1]], ids=["light", "medium", "dark"])
def test_skin_mask_finds_skin_of_every_tone_and_not_blue_or_grey(tone):
    img = canvas()
    img[50:150, 100:200] = tone.astype(np.uint8)
    img[180:220, 10:60] = (128, 128, 128)  # grey: chroma neutral, not skin
    mask = skin_mask(img)
    assert mask[60:140, 110:190].all()
    assert not mask[:40].any() and not mask[185:215, 15:55].any()


def test_clean_mask_removes_speckles_and_fills_pinholes():
    mask = np.zeros((100, 100), np.uint8)
    mask[20:80, 20:80] = 255
    mask[50, 50] = 0  # a nail highlight
    mask[5, 5] = 255  # a speck of noise
    out = clean_mask(mask, SkinFilterParams(open_px=3, close_px=3))
    assert out[50, 50] == 255 and out[5, 5] == 0
    assert clean_mask(mask, SkinFilterParams(open_px=0, close_px=0)) is mask  # 0 and 0: untouched


def test_skin_filter_params_refuse_bad_bounds():
    with pytest.raises(ValueError, match="cr_min"):
        SkinFilterParams(cr_min=300).validate()
    with pytest.raises(ValueError, match="cr_min <= cr_max"):
        SkinFilterParams(cr_min=170, cr_max=140).validate()


def draw_hand_shape(fingers: int) -> np.ndarray:
    """A synthetic skin silhouette: palm disc, forearm to the bottom edge, ``fingers`` fingers."""
    img = canvas()
    skin = tuple(int(v) for v in SKIN_TONES[2])
    cv2.circle(img, (160, 130), 30, skin, -1)
    cv2.rectangle(img, (140, 130), (180, 239), skin, -1)
    for k in range(fingers):
        ang = np.radians(-40 + 80 * (k + 0.5) / max(fingers, 1)) if fingers > 1 else 0.0
        tip = (int(160 + 85 * np.sin(ang)), int(130 - 85 * np.cos(ang)))
        cv2.line(img, (160, 130), tip, skin, 10)
    return img


def test_hand_finder_puts_the_palm_at_the_free_end_not_on_the_forearm():
    img = draw_hand_shape(0)
    cands = find_candidates(filtered_mask(img), rgb=img)
    c = cands[0]
    x, y = c.origin[0] + c.centre[0] / c.scale, c.origin[1] + c.centre[1] / c.scale
    assert abs(x - 160) < 6 and abs(y - 130) < 8 and c.touches_border
    assert 22 < c.radius / c.scale < 34


def test_a_palm_moved_off_the_widest_point_keeps_it_as_the_other_palm():
    img = canvas()
    skin = tuple(int(v) for v in SKIN_TONES[2])
    cv2.rectangle(img, (138, 100), (182, 239), skin, -1)  # a forearm wider than the fist on it
    cv2.circle(img, (160, 80), 19, skin, -1)
    c = find_candidates(filtered_mask(img))[0]
    assert c.touches_border and c.widest is not None
    to_image = lambda cand: (cand.origin[0] + cand.centre[0] / cand.scale, cand.origin[1] + cand.centre[1] / cand.scale)  # noqa: E731
    x, y = to_image(c)
    assert abs(x - 160) < 6 and y < 100  # the palm: the fist at the free end
    other = c.other_palm()
    ox, oy = to_image(other)
    assert abs(ox - 160) < 6 and oy > 120 and other.radius > c.radius  # the widest point, on the forearm
    assert other.widest is None and other.other_palm() is None and other.mask is c.mask and other.box == c.box
    # a hand whose widest point is its palm, and a region clear of the edges, have no other palm
    assert find_candidates(filtered_mask(draw_hand_shape(0)))[0].widest is None
    free = canvas()
    cv2.ellipse(free, (160, 120), (60, 25), 0, 0, 360, skin, -1)
    assert find_candidates(filtered_mask(free))[0].other_palm() is None


def test_with_other_palms_appends_them_after_the_candidates():
    from rps_perception.classifier import with_other_palms

    img = canvas()
    skin = tuple(int(v) for v in SKIN_TONES[2])
    cv2.rectangle(img, (138, 100), (182, 239), skin, -1)
    cv2.circle(img, (160, 80), 19, skin, -1)
    cv2.circle(img, (50, 60), 25, skin, -1)  # a second region, clear of the edges
    cands = find_candidates(filtered_mask(img))
    rows, alt_of = with_other_palms(cands)
    k = next(i for i, c in enumerate(cands) if c.widest is not None)
    assert len(rows) == len(cands) + 1 and rows[: len(cands)] == cands
    assert alt_of.tolist() == [-1] * len(cands) + [k] and rows[-1].centre == cands[k].other_palm().centre
    assert with_other_palms([])[1].shape == (0,)


def test_finger_features_count_fingers():
    from rps_perception.features import FEATURE_NAMES

    idx = FEATURE_NAMES.index("fingers_2_6r")
    counts = []
    for n in (0, 2, 5):
        img = draw_hand_shape(n)
        cand = find_candidates(filtered_mask(img))[0]
        f = candidate_features(cand, cv2.cvtColor(img, cv2.COLOR_RGB2GRAY))
        assert f.shape == (N_FEATURES,) and np.all(np.isfinite(f))
        counts.append(f[idx])
    assert counts[0] < counts[1] < counts[2]


def test_features_do_not_depend_on_hand_size():
    from rps_perception.features import FEATURE_NAMES

    img = draw_hand_shape(2)
    small = cv2.resize(img, (160, 120), interpolation=cv2.INTER_AREA)
    small = cv2.copyMakeBorder(small, 0, 120, 80, 80, cv2.BORDER_REPLICATE)
    fa = candidate_features(find_candidates(filtered_mask(img))[0], img[:, :, 0])
    fb = candidate_features(find_candidates(filtered_mask(small))[0], small[:, :, 0])
    idx = FEATURE_NAMES.index("fingers_2_6r")
    assert fa[idx] == fb[idx]


def test_elm_fits_separable_toy_problem_exactly():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(-2, 0.5, (40, 5)), rng.normal(2, 0.5, (40, 5))])
    y = np.array(["a"] * 40 + ["b"] * 40)
    # alpha 1e-4, not less: 100 units on 80 samples leave the system rank-deficient, and at 1e-6
    # the output weights grow to a norm of 3e4, so that float32 rounding differences of 1e-7
    # between BLAS kernels (seen on an AMD EPYC machine) flip answers; at 1e-4 their norm is 1.5
    elm = ExtremeLearningMachine(n_hidden=100, alpha=1e-4, random_state=1).fit(x, y)
    assert (elm.predict(x) == y).all()
    # more hidden units than samples and no ridge: the targets are interpolated
    big = ExtremeLearningMachine(n_hidden=200, alpha=0.0, random_state=1).fit(x, y)
    scores = big.decision_function(x)
    assert np.allclose(scores[:40, 0], 1.0, atol=1e-2) and np.allclose(scores[40:, 1], 1.0, atol=1e-2)


def test_elm_same_seed_same_model_and_save_load_identical(tmp_path):
    rng = np.random.default_rng(1)
    x, y = rng.normal(size=(60, 8)), rng.choice(["r", "p", "s"], 60)
    a = ExtremeLearningMachine(50, random_state=3).fit(x, y)
    b = ExtremeLearningMachine(50, random_state=3).fit(x, y)
    c = ExtremeLearningMachine(50, random_state=4).fit(x, y)
    assert np.array_equal(a.decision_function(x), b.decision_function(x))
    assert not np.array_equal(a.decision_function(x), c.decision_function(x))
    path = a.save(tmp_path / "m.npz")
    loaded = ExtremeLearningMachine.load(path)
    assert np.array_equal(loaded.decision_function(x), a.decision_function(x))
    assert loaded.classes_.tolist() == a.classes_.tolist()


def test_elm_projection_onto_principal_axes(tmp_path):
    rng = np.random.default_rng(7)
    # the classes differ along two axes of large variance; eight more axes are small noise
    signal = rng.choice([-3.0, 3.0], (400, 2)) + rng.normal(0, 0.3, (400, 2))
    x = np.concatenate([signal, rng.normal(0, 0.05, (400, 8))], axis=1) @ np.linalg.qr(rng.normal(size=(10, 10)))[0]
    y = np.array(["a", "b", "c", "d"])[(signal[:, 0] > 0) * 2 + (signal[:, 1] > 0)]
    full = ExtremeLearningMachine(60, random_state=2).fit(x, y)
    same = ExtremeLearningMachine(60, random_state=2, n_components=10).fit(x, y)  # all axes: no projection
    assert np.array_equal(full.decision_function(x), same.decision_function(x))
    small = ExtremeLearningMachine(60, random_state=2, n_components=2).fit(x, y)
    assert small.projection_.shape == (10, 2) and small.input_weights_.shape == (2, 60)
    assert np.allclose(small.projection_.T @ small.projection_, np.eye(2), atol=1e-5)
    assert (small.predict(x) == y).mean() > 0.97  # the two axes that matter are the two kept
    loaded = ExtremeLearningMachine.load(small.save(tmp_path / "p.npz"))
    assert loaded.n_components == 2
    assert np.array_equal(loaded.decision_function(x), small.decision_function(x))
    with pytest.raises(ValueError, match="n_components"):
        ExtremeLearningMachine(10, n_components=0)


def test_elm_reads_version_1_files_without_a_projection(tmp_path):
    rng = np.random.default_rng(8)
    x, y = rng.normal(size=(80, 5)), rng.choice(["r", "p"], 80)
    model = ExtremeLearningMachine(30, random_state=1).fit(x, y)
    with np.load(model.save(tmp_path / "v2.npz")) as data:
        header = json.loads(str(data["header"]))
        arrays = {k: data[k] for k in data.files if k not in ("header", "projection_")}
    header["version"] = 1
    np.savez(tmp_path / "v1.npz", header=np.array(json.dumps(header)), **arrays)
    old = ExtremeLearningMachine.load(tmp_path / "v1.npz")
    assert np.array_equal(old.decision_function(x), model.decision_function(x))


def test_elm_refuses_bad_files(tmp_path):
    with pytest.raises(ModelFileError, match="no such"):
        ExtremeLearningMachine.load(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a model at all")
    with pytest.raises(ModelFileError, match="not a readable"):
        ExtremeLearningMachine.load(junk)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, header=np.array(json.dumps({"format": "other", "version": 1})))
    with pytest.raises(ModelFileError):
        ExtremeLearningMachine.load(foreign)
    with pytest.raises(ValueError, match="NaN"):
        ExtremeLearningMachine(10).fit(np.array([[np.nan], [1.0]]), np.array(["a", "b"]))


def test_debouncer_publishes_once_per_showing():
    d = GestureDebouncer(stable_frames=3, release_frames=2)
    seq = ["none", "rock", "paper", "paper", "paper", "paper", "rock", "paper", "none", "paper", "paper", "paper"]
    out = [d.update(s) for s in seq]
    # paper stable at frame 5 -> published; flicker and a one-frame gap do not re-publish
    assert [o for o in out if o] == ["paper"] and out[4] == "paper"
    d2 = GestureDebouncer(stable_frames=2, release_frames=2)
    seq2 = ["rock", "rock", "none", "none", "scissors", "scissors"]
    assert [o for o in (d2.update(s) for s in seq2) if o] == ["rock", "scissors"]


def test_renderer_is_deterministic_and_labels_right():
    a = render_scene("paper", scene_rng(5, 3))
    b = render_scene("paper", scene_rng(5, 3))
    c = render_scene("paper", scene_rng(5, 4))
    assert a.image.shape == (240, 320, 3) and a.image.dtype == np.uint8
    assert np.array_equal(a.image, b.image) and not np.array_equal(a.image, c.image)
    assert a.label == "paper" and a.hand_mask.sum() > 300
    none = render_scene("none", scene_rng(5, 5))
    assert none.label == "none" and not none.hand_mask.any()


def test_renderer_varies_skin_tone_and_hand_size():
    tones, sizes = [], []
    for i in range(40):
        s = render_scene("rock", scene_rng(9, i))
        tones.append(s.image[s.hand_mask].mean())
        sizes.append(s.palm_width)
    assert max(tones) - min(tones) > 80 and max(sizes) / min(sizes) > 1.6


def test_fit_to_camera_keeps_aspect_ratio():
    img = np.zeros((480, 1280, 3), np.uint8)
    img[:, 600:680] = 255  # a vertical bar in the middle
    out = fit_to_camera(img)
    assert out.shape == (240, 320, 3)
    cols = np.flatnonzero(out[120, :, 0] > 127)
    assert 148 <= cols.min() and cols.max() <= 171  # 80 px -> 20 px, centred, not stretched


def test_list_images_errors(tmp_path):
    with pytest.raises(DatasetError, match="not a directory"):
        list_images(tmp_path / "nope")
    with pytest.raises(DatasetError, match="no images"):
        list_images(tmp_path)


def test_shipped_model_loads_and_classifies_rendered_frames():
    clf = GestureClassifier()
    assert default_model_path().is_file()
    labels = [
        clf.classify(render_scene(c, scene_rng(77, i)).image).label
        for i, c in enumerate(["rock", "paper", "scissors", "none"] * 10)
    ]
    truth = ["rock", "paper", "scissors", "none"] * 10
    acc = np.mean([a == b for a, b in zip(labels, truth, strict=True)])
    assert acc > 0.5  # far above chance (0.25) on frames the model never saw


def test_a_real_photograph_of_a_face_is_not_a_hand():
    """The one real photograph at hand: matplotlib's sample portrait (Grace Hopper, in uniform).
    Her face and neck are skin regions, and none of them may be read as a move."""
    import matplotlib.cbook

    from rps_perception import classifier

    photo = fit_to_camera(read_rgb(matplotlib.cbook.get_sample_data("grace_hopper.jpg", asfileobj=False)))
    clf = GestureClassifier()
    looks = list(clf.looks(photo))
    assert max(r.area for r in looks[0].regions) > 1000  # the face is found as skin, and is a candidate
    assert any(classifier.region_candidate_list(f) for f in looks)
    result = clf.classify(photo)
    assert result.label == "none" and result.margin < clf.min_margin


def test_colour_parts_are_scored_only_when_no_region_is_clearly_a_hand(monkeypatch):
    from rps_perception import classifier

    clf = GestureClassifier(retry_skins=(), segments=False, dark_look=False, balance_look=False)  # one look
    #   per frame (the retries have a test of their own)
    calls = []
    real = classifier.part_candidate_list
    monkeypatch.setattr(classifier, "part_candidate_list", lambda frame: calls.append(1) or real(frame))
    branches = set()
    other_palms = parts_won = 0
    for i, c in enumerate(["rock", "paper", "scissors", "none"] * 8):
        img = render_scene(c, scene_rng(91, i)).image
        calls.clear()
        result = clf.classify(img)
        frame = classifier.frame_regions(img)
        own = classifier.region_candidate_list(frame)
        regions, alt_of = classifier.with_other_palms(own)
        feats = classifier.described_candidates(regions, frame)[1]
        region_margin = clf.decide(feats, alt_of)[2]
        # the regions are scored, then the other palms of those not clear hands yet
        own_scores = clf.scores(classifier.described_candidates(own, frame)[1])
        wanted = classifier.other_palm_wanted(clf.margins(own_scores)[1])
        expect = own + [c.other_palm() for c, w in zip(own, wanted, strict=True) if w and c.widest is not None]
        scored, scores, cls, margin = clf._palms_scored(own, frame)
        assert [c.centre for c in scored] == [c.centre for c in expect]
        assert np.allclose(scores, clf.scores(classifier.described_candidates(expect, frame)[1]), atol=1e-4)
        assert all(np.array_equal(a, b) for a, b in zip((cls, margin), clf.margins(scores), strict=True))
        other_palms += len(scored) - len(own)
        large = any(r.area >= classifier.SPLIT_MIN_AREA for r in frame.regions)
        split = bool(calls)
        assert split == (large and region_margin <= classifier.SPLIT_SKIP_MARGIN)
        if split or not large:  # then every candidate was scored: the same answer as scoring them all
            _, feats_all, alt_all = classifier.frame_candidates(img)
            label, k, _, _ = clf.decide(feats_all, alt_all)
            assert result.label == label
            # the answer is a colour part when its row (or the row it is the other palm of) is one
            own_row = k if k is None or alt_all[k] < 0 else int(alt_all[k])
            assert result.part == (label != "none" and own_row >= len(own))
            parts_won += result.part
        else:  # the split was skipped for a region that is a hand by more than the skip margin
            assert result.label != "none" and result.margin > classifier.SPLIT_SKIP_MARGIN
        branches.add((split, large))
    assert {(True, True), (False, True)} <= branches  # both ways were taken
    assert other_palms > 0 and parts_won > 0


def test_a_frame_without_a_hand_is_looked_at_again_through_the_retry_boxes(monkeypatch):
    from rps_perception import classifier

    blind = SkinFilterParams(cr_min=200, cr_max=255, cb_min=0, cb_max=60)  # takes no skin: finds nothing
    only = {"segments": False, "dark_look": False, "balance_look": False}  # the skin boxes' looks alone
    one_look = GestureClassifier(retry_skins=(), **only)
    rescued = GestureClassifier(skin=blind, retry_skins=(blind, classifier.DEFAULT_SKIN_FILTER), **only)
    boxes, looked = [], []
    real_regions, real_look = classifier.regions_of, rescued._look
    monkeypatch.setattr(classifier, "regions_of", lambda small, box, *a: boxes.append(box) or real_regions(small, box, *a))  # noqa: E501
    monkeypatch.setattr(rescued, "_look", lambda frame: looked.append(frame) or real_look(frame))
    outcomes = set()
    for i, c in enumerate(["rock", "paper", "scissors", "none"] * 4):
        img = render_scene(c, scene_rng(97, i)).image
        reference = one_look.classify(img)  # the default box alone
        boxes.clear()
        looked.clear()
        result = rescued.classify(img)
        assert boxes == [blind, blind, classifier.DEFAULT_SKIN_FILTER]
        # a look with an earlier look's regions is skipped: the blind box's second, and the
        # default box's when it finds no region either
        assert len(looked) == 1 + bool(real_regions(classifier.half_frame(img)).regions)
        found = reference.label != "none" and reference.margin > rescued.retry_margin
        assert result.label == (reference.label if found else "none")
        if found:
            assert result.box == reference.box and result.margin == pytest.approx(reference.margin)
        outcomes.add(found)
    assert outcomes == {True, False}
    default = GestureClassifier()  # a hand found on the first look is the answer: no second look, no segments
    hands = [i for i in range(8) if one_look.classify(render_scene("paper", scene_rng(97, i)).image).label == "paper"]
    assert hands
    boxes.clear()
    default.classify(render_scene("paper", scene_rng(97, hands[0])).image)
    assert boxes == [classifier.DEFAULT_SKIN_FILTER]


def test_which_look_answers_a_frame_with_and_without_a_relook():
    from rps_perception.classifier import GestureResult as A

    from rps_perception import classifier

    plain, relook = GestureClassifier(), GestureClassifier(relook_margin=1.0)
    taken = []

    def later(*answers):  # the later looks' answers, noting which were asked for
        for a in answers:
            taken.append(a)
            yield a

    weak, clear, clearer = A(label="rock", margin=0.5), A(label="paper", margin=1.5), A(label="scissors", margin=2.5)
    # a hand at the first look is the answer; its later looks are not even made
    assert plain.choose(weak, later(clear)) is weak and taken == []
    # a frame without a hand: the first retry hand by more than retry_margin, with or without a relook
    none = A(label="none", margin=-1.0)
    faint = A(label="rock", margin=plain.retry_margin / 2)
    for clf in (plain, relook):
        taken.clear()
        assert clf.choose(none, later(faint, clear, clearer)) is clear and taken == [faint, clear]
        assert clf.choose(none, later(faint)) is none
    # a weak first-look hand under relook: the clearest hand over every look, the first if none is clearer
    taken.clear()
    assert relook.choose(weak, later(clear, faint, clearer)) is clearer and len(taken) == 3
    assert relook.choose(weak, later(faint, A(label="none", margin=-3.0))) is weak
    assert relook.choose(clear, later(clearer)) is clear  # not weak: answered at once
    # a first-look hand that is a colour part of a region is weak under part_relook_margin alone
    part, clear_part = A(label="rock", margin=0.5, part=True), A(label="rock", margin=1.5, part=True)
    no_part = GestureClassifier(part_relook_margin=0.0)
    assert plain.part_relook_margin == classifier.PART_RELOOK_MARGIN == 1.0 and plain.relook_margin == 0
    taken.clear()
    assert plain.choose(part, later(faint, clear)) is clear and taken == [faint, clear]
    assert plain.choose(part, later(faint)) is part  # nothing clearer: the part stays the answer
    assert plain.choose(clear_part, later(clearer)) is clear_part  # clear enough: answered at once
    taken.clear()
    assert no_part.choose(part, later(clear)) is part and taken == []


def test_forced_choice_gives_the_clearest_hand_where_classify_gives_none():
    from rps_perception import classifier

    strict = GestureClassifier(min_margin=50.0)  # no candidate is a hand by 50: every frame is none
    plain = GestureClassifier()
    for i, c in enumerate(["rock", "paper", "scissors", "none"] * 3):
        img = render_scene(c, scene_rng(83, i)).image
        found = plain.classify(img)
        assert plain.classify_hand(img) == found or found.label == "none"  # a hand found stays the answer
        assert strict.classify(img).label == "none"
        forced = strict.classify_hand(img)
        # the best row over every look, read as its best hand class however small its margin
        looks = [strict._look(frame) for frame in strict.looks(img)]
        clearest = max((g for g in looks if g.scores), key=lambda g: g.margin, default=None)
        if clearest is None:
            assert forced.label == "none"
            continue
        assert forced.margin == clearest.margin and forced.box is not None
        hands = {k: v for k, v in clearest.scores.items() if k != classifier.NONE}
        assert forced.label == max(hands, key=hands.get)


def test_the_retry_boxes_widen_and_narrow_the_default_box():
    from rps_perception.skin_filter import DEFAULT_SKIN_FILTER, NARROW_SKIN_FILTER, WIDE_SKIN_FILTER

    pale = np.full((8, 8, 3), (232, 228, 236), np.uint8)  # very light skin under a cool white balance
    wall = np.full((8, 8, 3), (218, 206, 180), np.uint8)  # a pale beige wall (Cr 136): skin to the default box
    assert not skin_mask(pale).any() and skin_mask(pale, WIDE_SKIN_FILTER).all()
    assert skin_mask(wall).all() and not skin_mask(wall, NARROW_SKIN_FILTER).any()
    assert WIDE_SKIN_FILTER.cr_min < DEFAULT_SKIN_FILTER.cr_min < NARROW_SKIN_FILTER.cr_min


def test_shape_member_screens_out_clear_non_hands_and_classify_scores_as_the_full_path():
    from rps_perception import classifier

    clf = GestureClassifier()
    screened_any = kept_any = False
    for i, c in enumerate(["rock", "paper", "scissors", "none"] * 4):
        frame = classifier.frame_regions(render_scene(c, scene_rng(93, i)).image)
        cands = classifier.region_candidate_list(frame) + classifier.part_candidate_list(frame)
        if not cands:
            continue
        feats = classifier.described_candidates(cands, frame)[1]
        full = clf.scores(feats)
        # what classify computes, without the HOG of the screened candidates: the same scores
        assert np.allclose(clf._candidate_scores(cands, frame), full, atol=1e-4)
        first = clf.model.member_scores(clf.screen_member, feats)
        screened = clf.margins(first)[1] < classifier.SHAPE_SCREEN_MARGIN
        assert np.array_equal(full[screened], first[screened])  # the shape member's own scores
        assert np.allclose(full[~screened], clf.model.decision_function(feats)[~screened], atol=1e-4)
        screened_any |= bool(screened.any())
        kept_any |= bool((~screened).any())
    assert screened_any and kept_any


@pytest.mark.parametrize(("prefix", "same"), [("hog_", 0.9), ("inner_hog_", 0.85)])  # the inner patch, at
def test_hog_patch_follows_the_hand_when_it_turns(prefix, same):  # 8 px per R, sees the turned outline's jaggies
    from rps_perception.features import FEATURE_NAMES

    hog = np.char.startswith(np.array(FEATURE_NAMES), prefix)
    assert hog.sum() == 324
    img = draw_hand_shape(2)
    feats = []
    for angle in (0, 30, 150):
        turned = cv2.warpAffine(
            img, cv2.getRotationMatrix2D((160, 130), angle, 1.0), (320, 240), borderMode=cv2.BORDER_REPLICATE
        )
        cand = find_candidates(filtered_mask(turned))[0]
        feats.append(candidate_features(cand, cv2.cvtColor(turned, cv2.COLOR_RGB2GRAY))[hog])
    # the patch is turned with the hand, so its gradient histograms hardly change; the same hand
    # with 5 fingers instead of 2 changes them more
    other = draw_hand_shape(5)
    cand = find_candidates(filtered_mask(other))[0]
    five = candidate_features(cand, cv2.cvtColor(other, cv2.COLOR_RGB2GRAY))[hog]
    assert np.corrcoef(feats[0], feats[1])[0, 1] > same
    assert np.corrcoef(feats[0], feats[2])[0, 1] > same
    assert np.corrcoef(feats[0], five)[0, 1] < min(np.corrcoef(feats[0], feats[1])[0, 1], same)


def test_inner_patch_is_the_middle_of_the_outer_one_at_twice_the_resolution():
    from rps_perception.features import CROP_RADII, INNER_HALF_WIDTH, orientation, turned_patch, turned_patches

    img = draw_hand_shape(3)
    grey = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
    cand = find_candidates(filtered_mask(img))[0]
    rot = orientation(*cand.centre, cand.radius, cv2.moments(cand.mask, binaryImage=True))
    both = turned_patches(grey, cand, rot)
    assert both.shape == (32, 64) and INNER_HALF_WIDTH == CROP_RADII / 2
    outer, inner = both[:, :32].astype(float), both[:, 32:]
    # the inner patch is sampled where a warp of [-2 R, 2 R] alone would sample
    assert np.array_equal(inner, turned_patch(grey, cand, rot, INNER_HALF_WIDTH))
    # the outer one is the area average of the same fine warp: close to a direct coarse warp
    direct = turned_patch(grey, cand, rot, CROP_RADII).astype(float)
    assert direct.std() > 10  # the hand's edge runs through it: the comparison means something
    assert np.corrcoef(outer.ravel(), direct.ravel())[0, 1] > 0.95
    # and the inner patch is the outer one's middle, at twice the resolution
    middle = outer[8:24, 8:24]
    shrunk = cv2.resize(inner.astype(float), (16, 16), interpolation=cv2.INTER_AREA)
    assert np.corrcoef(shrunk.ravel(), middle.ravel())[0, 1] > 0.95
    assert np.corrcoef(shrunk.ravel(), outer[0:16, 0:16].ravel())[0, 1] < 0.9


def _nearest_samples(mask, cx, cy, r, dx, dy):
    h, w = mask.shape
    xi, yi = np.rint(cx + dx * r).astype(int), np.rint(cy + dy * r).astype(int)
    ok = (xi >= 0) & (xi < w) & (yi >= 0) & (yi < h)
    out = np.zeros(dx.shape, np.uint8)
    out[ok] = mask[yi[ok], xi[ok]]
    return out


def test_mask_profile_matches_direct_sampling():
    from rps_perception import features as F

    rng = np.random.default_rng(4)
    for _ in range(20):
        mask = (rng.random((40, 50)) < rng.uniform(0.2, 0.95)).astype(np.uint8)
        cx, cy, r = rng.uniform(5, 45), rng.uniform(5, 35), rng.uniform(2, 9)
        runs, cover, last = F._mask_profile(mask, cx, cy, r, F._RING_DX, F._RING_DY, F._RAY_DX, F._RAY_DY)

        rings = _nearest_samples(mask, cx, cy, r, F._RING_DX, F._RING_DY)
        want_runs = ((rings == 1) & (np.roll(rings, 1, axis=1) == 0)).sum(1) * ~rings.all(1)
        assert np.array_equal(runs, want_runs) and np.allclose(cover, rings.mean(1))
        rays = _nearest_samples(mask, cx, cy, r, F._RAY_DX, F._RAY_DY)
        assert np.array_equal(last, np.cumprod(rays, axis=1).sum(1).astype(int) - 1)


def test_longest_circular_run():
    from rps_perception.features import _longest_circular_run

    assert _longest_circular_run(np.zeros(8, bool)) == 0
    assert _longest_circular_run(np.ones(8, bool)) == 8
    assert _longest_circular_run(np.array([1, 1, 0, 0, 1, 0, 1, 1], bool)) == 4  # wraps around
    rng = np.random.default_rng(2)
    for _ in range(50):
        f = rng.random(int(rng.integers(1, 30))) < 0.6
        doubled = np.concatenate([f, f])
        best = max((len(run) for run in "".join("1" if v else "0" for v in doubled).split("0")), default=0)
        assert _longest_circular_run(f) == min(best, len(f))


def test_weighted_elm_lets_a_rare_class_count():
    rng = np.random.default_rng(5)
    # two overlapping classes, the second 20 times rarer: unweighted, the fit leans to the first
    x = np.concatenate([rng.normal(0.0, 1.0, (2000, 2)), rng.normal(1.0, 1.0, (100, 2))])
    y = np.array(["common"] * 2000 + ["rare"] * 100)
    from rps_perception.training import class_weights

    plain = ExtremeLearningMachine(50, alpha=1e-3, random_state=0).fit(x, y)
    weighted = ExtremeLearningMachine(50, alpha=1e-3, random_state=0).fit(x, y, sample_weight=class_weights(y, 1.0))
    rare = y == "rare"
    recall = [(m.predict(x[rare]) == "rare").mean() for m in (plain, weighted)]
    assert recall[1] > recall[0] + 0.3
    with pytest.raises(ValueError, match="sample_weight"):
        plain.fit(x, y, sample_weight=np.ones(3))
    with pytest.raises(ValueError, match="sample_weight"):
        plain.fit(x, y, sample_weight=-np.ones(len(y)))


def test_elm_fit_in_blocks_equals_fit_at_once(monkeypatch):
    from rps_perception import elm as E

    rng = np.random.default_rng(6)
    x, y = rng.normal(size=(500, 6)), rng.choice(["a", "b", "c"], 500)
    w = rng.uniform(0.5, 2.0, 500)
    whole = E.ExtremeLearningMachine(40, random_state=2).fit(x, y, sample_weight=w)
    monkeypatch.setattr(E, "FIT_BLOCK", 64)
    blocks = E.ExtremeLearningMachine(40, random_state=2).fit(x, y, sample_weight=w)
    # float32 products per block: equal to rounding, where a block lost or counted twice is O(1)
    assert np.abs(whole.decision_function(x) - blocks.decision_function(x)).max() < 1e-3


def test_renderer_shows_close_ups_with_the_fingers_in_view():
    from rps_tutor_sim.hand_renderer import CLOSE_UP_PALM_PX, PALM_PX

    close = 0
    for i in range(60):
        s = render_scene("paper", scene_rng(13, i))
        assert PALM_PX[0] <= s.palm_width <= CLOSE_UP_PALM_PX[1]
        if s.palm_width > PALM_PX[1]:
            close += 1
            assert s.meta["centre"][1] >= min(1.6 * s.palm_width, 240 - 0.5 * s.palm_width) - 0.1
    assert 2 <= close <= 20  # about 15 % of 60


def test_profile_spectrum_matches_numpy_fft():
    from rps_perception import features as F

    rng = np.random.default_rng(9)
    for _ in range(20):
        extent = rng.uniform(0, 4, F.RAY_ANGLES) * (rng.random(F.RAY_ANGLES) < 0.7)
        expected = np.abs(np.fft.rfft(extent))[: F.FOURIER_TERMS + 1]
        assert np.allclose(F._spectrum(extent, F._DFT_COS, F._DFT_SIN), expected, rtol=1e-10, atol=1e-10)


def _opencv_hull_measures(contour, r):
    """features._hull_measures the way OpenCV measures it, or None where OpenCV's hull visits a
    point the outline passes twice (its choice of index there is its sort's) or it raises."""
    hull = cv2.convexHull(contour.reshape(-1, 1, 2), returnPoints=False)[:, 0]
    seen = {}
    for x, y in contour.tolist():
        seen[(x, y)] = seen.get((x, y), 0) + 1
    if any(seen[tuple(contour[i].tolist())] > 1 for i in hull):
        return None
    try:
        defects = cv2.convexityDefects(contour.reshape(-1, 1, 2), hull.reshape(-1, 1))
    except cv2.error:
        return None
    depth = np.zeros(0) if defects is None else defects[:, 0, 3] / 256.0 / r
    return (cv2.contourArea(contour[hull]), float(np.count_nonzero(depth > 0.5)),
            float(np.count_nonzero(depth > 1.0)), float(depth.max(initial=0.0)))  # fmt: skip


def test_hull_measures_and_shape_vector_match_opencv_and_numpy():
    from rps_perception import features as F

    checked = 0
    for i, c in enumerate(["rock", "paper", "scissors"] * 3):
        img = render_scene(c, scene_rng(99, i)).image
        for cand in find_candidates(filtered_mask(img)):
            contours, _ = cv2.findContours(cand.mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
            contour = max(contours, key=cv2.contourArea)[:, 0, :]
            got = F._hull_measures(contour, cand.radius)
            assert got[0] == cv2.contourArea(cv2.convexHull(contour))  # the true hull's area, always
            expected = _opencv_hull_measures(contour, cand.radius)
            if expected is not None:
                assert got == pytest.approx(expected, rel=0, abs=0)  # bit for bit
                checked += 1
            m = cv2.moments(cand.mask, binaryImage=True)
            hu = cv2.HuMoments(m).ravel()
            profile, region = np.linspace(0, 3, 5), np.array([0.5, 2.0])
            vec = F._shape_vector(profile, region, hu)
            log_hu = -np.sign(hu) * np.log10(np.abs(hu) + 1e-30) / 10.0
            assert np.array_equal(vec, np.concatenate([profile, region, log_hu]).astype(np.float32))
    assert checked >= 9
    # a 10 x 10 square outline with a notch 4 deep in its top side: one defect, 4 px deep
    notch = [(x, 0) for x in range(0, 4)] + [(4, y) for y in range(0, 4)] + [(5, 4)]
    notch += [(6, y) for y in range(3, -1, -1)]
    notch += [(x, 0) for x in range(7, 10)] + [(10, y) for y in range(0, 10)] + [(x, 10) for x in range(10, 0, -1)]
    notch += [(0, y) for y in range(10, 0, -1)]
    points = np.array(notch, np.int32)[::-1].copy()  # either direction
    for outline in (points, points[::-1].copy()):
        area, d05, d10, dmax = F._hull_measures(outline, 2.0)
        assert area == 100.0 and (d05, d10) == (1.0, 1.0) and dmax == pytest.approx(4 / 2.0)
    # an outline that passes a pixel twice (two lobes joined at it): the true hull's area
    lobes = np.array([(0, 0), (1, 1), (2, 2), (3, 1), (4, 0), (3, -1), (2, -2), (1, -1), (0, 0), (-1, 1), (-2, 2),
                      (-3, 1), (-4, 0), (-3, -1), (-2, -2), (-1, -1)], np.int32)  # fmt: skip
    assert F._hull_measures(lobes, 1.0)[0] == cv2.contourArea(cv2.convexHull(lobes)) == 24.0
    assert F._hull_measures(np.zeros((5, 2), np.int32), 1.0) == (0.0, 0.0, 0.0, 0.0)


def test_hull_point_order_is_the_argsort_of_x_then_y_then_index():
    from rps_perception import features as F

    rng = np.random.default_rng(4)
    for n in (0, 1, 2, 7, 50, 400):
        pts = rng.integers(0, 12 if n > 20 else 160, (n, 2)).astype(np.int32)  # duplicates among the many
        keys = (pts[:, 0].astype(np.int64) * 65536 + pts[:, 1]) * max(n, 1) + np.arange(n)
        np.testing.assert_array_equal(F._xy_order(pts), np.argsort(keys))


def test_filled_crop_matches_opencv_padding_and_flood_fill():
    from rps_perception.image_kernels import filled_crop

    rng = np.random.default_rng(11)
    for density in (0.0, 0.2, 0.5, 0.7, 0.9, 1.0):
        for i in range(12):
            pad = 1 + i % 3
            shape = (30, 40) if i < 6 else tuple(int(v) for v in rng.integers(1, 25, 2))
            region = (rng.random(shape) < density).astype(np.uint8)
            if i % 4 == 3:  # blobs with holes, not speckle
                region = cv2.morphologyEx(region, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
            padded = cv2.copyMakeBorder(region, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=0)
            flood = padded.copy()
            cv2.floodFill(flood, np.zeros((padded.shape[0] + 2, padded.shape[1] + 2), np.uint8), (0, 0), 2)
            filled, holes, filled_px, hole_px = filled_crop(region, pad)
            assert np.array_equal(filled, (flood != 2).astype(np.uint8))
            assert np.array_equal(holes, filled - padded)
            assert (filled_px, hole_px) == (np.count_nonzero(filled), np.count_nonzero(holes))
    ring = np.zeros((9, 9), np.uint8)
    cv2.circle(ring, (4, 4), 3, 1, 1)  # a ring: its inside is a hole, filled
    filled, holes, _, hole_px = filled_crop(ring, 1)
    assert filled[5, 5] == 1 and holes[5, 5] == 1 and filled[0, 0] == 0 and hole_px == np.count_nonzero(holes) > 0
    with pytest.raises(ValueError, match="pad"):
        filled_crop(ring, 0)


def _opencv_disc_region(mask, cx, cy, radius):
    """What features._disc_region computes, the way OpenCV computes it."""
    disc = np.zeros_like(mask)
    cv2.circle(disc, (cx, cy), radius, 1, -1)
    clipped = mask & disc
    m = cv2.moments(clipped, binaryImage=True)
    contours, _ = cv2.findContours(clipped, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    contour = max(contours, key=cv2.contourArea)[:, 0, :] if contours else np.zeros((0, 2), np.int32)
    perimeter = cv2.arcLength(contour.reshape(-1, 1, 2), True) if len(contour) else 0.0
    moments = [m[k] for k in ("m00", "m10", "m01", "mu20", "mu11", "mu02")]
    return moments, cv2.HuMoments(m).ravel(), contour, perimeter


def test_disc_region_is_what_opencv_gives_of_the_mask_within_the_disc():
    from rps_perception.features import _STEP_X, _STEP_Y, CROP_RADII, _disc, _disc_region

    def check(mask, cx, cy, radius):
        moments, hu, contour, perimeter = _disc_region(mask, cx, cy, radius, _disc(radius), _STEP_X, _STEP_Y)
        ref_moments, ref_hu, ref_contour, ref_perimeter = _opencv_disc_region(mask, cx, cy, radius)
        assert np.array_equal(contour, ref_contour)  # the same points in the same order
        assert moments.tolist() == ref_moments and np.array_equal(hu, ref_hu)  # bit for bit
        assert perimeter == ref_perimeter

    checked = 0
    for i in range(16):  # rendered candidates, about their palm and off it
        img = render_scene(("rock", "paper", "scissors", "none")[i % 4], scene_rng(98, i)).image
        for cand in find_candidates(filtered_mask(img)):
            cx, cy, r = int(round(cand.centre[0])), int(round(cand.centre[1])), cand.radius
            for radius in (int(round(CROP_RADII * r)), int(round(2 * r))):
                check(cand.mask, cx, cy, radius)
                checked += 1
    assert checked >= 20
    rng = np.random.default_rng(13)  # random masks: several parts, single pixels, lines, holes
    for _ in range(300):
        h, w = (int(v) for v in rng.integers(5, 60, 2))
        mask = (rng.random((h, w)) < rng.uniform(0.1, 0.9)).astype(np.uint8)
        mask[0], mask[-1], mask[:, 0], mask[:, -1] = 0, 0, 0, 0  # candidates' masks are padded
        check(mask, int(rng.integers(-5, w + 5)), int(rng.integers(-5, h + 5)), int(rng.integers(0, 50)))
    empty = np.zeros((9, 9), np.uint8)
    moments, _, contour, perimeter = _disc_region(empty, 4, 4, 3, _disc(3), _STEP_X, _STEP_Y)
    assert moments[0] == 0 and len(contour) == 0 and perimeter == 0


def test_colour_split_kernels_match_brute_force():
    from rps_perception.hand_finder import _colour_sample, _nearest_centre, _widest_gap

    rng = np.random.default_rng(10)
    ycc = rng.integers(0, 256, (20, 25, 3), dtype=np.uint8)
    region = (rng.random((20, 25)) < 0.6).astype(np.uint8)
    colours = ycc.reshape(-1, 3).astype(np.float32)
    colours[:, 0] *= np.float32(0.4)
    inside = np.flatnonzero(region)
    sample, n = _colour_sample(ycc, region, 0.4, 100)
    step = max(1, len(inside) // 100)
    assert n == len(inside) and np.array_equal(sample, colours[inside[::step]])
    centres = rng.uniform(0, 255, (3, 3)).astype(np.float32)
    labels, counts = _nearest_centre(ycc, region, 0.4, centres)
    dist = ((colours[:, None, :].astype(np.float64) - centres[None]) ** 2).sum(-1)
    assert (labels.ravel()[inside] == np.argmin(dist[inside], axis=1) + 1).all()
    assert (np.delete(labels.ravel(), inside) == 0).all()
    assert counts.tolist() == np.bincount(labels.ravel(), minlength=4).tolist()
    pairs = [np.linalg.norm(a - b) for i, a in enumerate(centres.astype(np.float64)) for b in centres[i + 1 :]]
    assert np.isclose(_widest_gap(centres.astype(np.float64)), max(pairs))


def test_kmeans_gives_opencvs_centres_bit_for_bit():
    from rps_perception.kmeans import kmeans_pp

    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 10, 1.0)
    rng = np.random.default_rng(12)
    samples = [rng.integers(0, 6 if i % 2 else 256, (int(rng.integers(3, 500)), 3)).astype(np.float32)
               for i in range(120)]  # fmt: skip
    samples += [(rng.normal(0, 4, (400, 3)) + rng.uniform(0, 200, (3, 3))[rng.integers(0, 3, 400)]).astype(np.float32)
                for _ in range(60)]  # three colour blobs, as a hand before a wall gives  # fmt: skip
    samples.append(np.ones((10, 3), np.float32))  # one colour: every trial draws the same centre
    for data in samples:
        for seed, k, iters, eps in ((12345, 3, 10, 1.0), (7, 2, 4, 0.0), (0, 3, 1, 1.0)):
            cv2.setRNGSeed(seed)
            _, _, ref = cv2.kmeans(data, k, None, (crit[0], iters, eps), 1, cv2.KMEANS_PP_CENTERS)
            assert np.array_equal(kmeans_pp(data, k, iters, eps, seed), ref), (len(data), seed)
    with pytest.raises(ValueError, match="k_n"):
        kmeans_pp(np.zeros((2, 3), np.float32), 3, 10, 1.0, 1)  # fewer rows than clusters


def test_opened_parts_equal_opencv_opening_and_components_cluster_by_cluster():
    from rps_perception.hand_finder import _opened_parts

    cross = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))  # the hand finder's opening before

    rng = np.random.default_rng(11)
    for trial in range(40):
        h, w = rng.integers(8, 60, 2)
        blobs = cv2.resize(rng.integers(0, 4, (max(2, h // 6), max(2, w // 6))).astype(np.uint8), (int(w), int(h)),
                           interpolation=cv2.INTER_NEAREST)  # fmt: skip
        cluster = np.where(rng.random((h, w)) < 0.08, rng.integers(0, 4, (h, w)), blobs).astype(np.uint8)
        wanted = np.array([False, True, trial % 3 != 0, True])
        s, min_area, max_px = 0.5, 6.0, 0.9 * np.count_nonzero(cluster)
        labels, stats = _opened_parts(cluster, wanted, s, min_area, max_px)
        expect = []  # what the hand finder did before, with OpenCV
        for k in range(1, 4):
            if not wanted[k]:
                continue
            part = cv2.morphologyEx((cluster == k).astype(np.uint8), cv2.MORPH_OPEN, cross)
            n, lab, st, _ = cv2.connectedComponentsWithStats(part, connectivity=8)
            expect += [(lab == i, st[i]) for i in range(1, n) if st[i, 4] / (s * s) >= min_area and st[i, 4] < max_px]
        assert len(expect) > 0 or trial % 3 == 0
        # the same parts (OpenCV may number two parts of one cluster in another order)
        got = sorted((stats[i - 1].tolist(), np.flatnonzero(labels == i).tolist()) for i in range(1, len(stats) + 1))
        assert got == sorted((st.tolist(), np.flatnonzero(mask).tolist()) for mask, st in expect)
        assert set(np.unique(labels).tolist()) <= set(range(len(expect) + 1))


def test_chamfer_distance_is_opencvs_to_an_ulp():
    from rps_perception.image_kernels import chamfer_distance

    rng = np.random.default_rng(25)
    exact = 0
    for i in range(200):
        h, w = (int(v) for v in rng.integers(1, 70, 2))
        mask = (rng.random((h, w)) < rng.uniform(0.3, 1.0)).astype(np.uint8)
        if i % 3 == 0:
            mask = cv2.dilate(mask, np.ones((5, 5), np.uint8))
        ref = cv2.distanceTransform(mask, cv2.DIST_L2, 3)
        got = chamfer_distance(mask)
        assert got.dtype == np.float32 and got.shape == ref.shape
        finite = ref < 1e30  # no zero pixel at all: both leave the far value
        assert np.array_equal(finite, got < 1e30) and np.array_equal(got == 0, ref == 0)
        assert np.allclose(got[finite], ref[finite], rtol=1e-6, atol=0)
        exact += np.array_equal(got, ref)
    assert exact >= 150  # equal to the bit on most


def test_joined_runs_of_changing_values_fill_every_pixel_of_a_row():
    from rps_perception.image_kernels import joined_runs

    img = np.tile(np.array([1, 2], np.uint8), (5, 7))  # every pixel a run of its own value
    run_y, run_x0, run_x1, run_v, root = joined_runs(img, np.ones(256, np.bool_), True)
    assert len(run_y) == img.size and (run_x0 == run_x1).all()
    # each column of 1s is a part of its own: the 2s between keep them apart
    _, labels = cv2.connectedComponents((img == 1).astype(np.uint8), connectivity=8)
    parts_of_1 = {int(r) for r, v in zip(root, run_v, strict=True) if v == 1}
    assert len(parts_of_1) == labels.max()
    run_y, *_ = joined_runs(img, np.ones(256, np.bool_), False)
    assert len(run_y) == img.shape[0]  # by no value: one run a row


def test_palm_of_a_region_at_the_edge_is_the_widest_point_farthest_from_it():
    from rps_perception.hand_finder import _farthest_from_contact

    filled = np.zeros((40, 30), np.uint8)
    filled[5:38, 10:20] = 1  # a strip from the bottom edge (row 37 = 40 - pad - 1 with pad 2) upwards
    dist = cv2.distanceTransform(filled, cv2.DIST_L2, 3)
    tie = 0.8 * dist.max()
    y, x = _farthest_from_contact(filled, dist, tie, 2, False, False, False, True)
    assert dist[y, x] >= tie and y == int(np.argmax((dist >= tie).any(axis=1)))  # the topmost wide row
    y2, x2 = _farthest_from_contact(filled, dist, tie, 2, False, True, False, False)  # top edge: row 2, empty
    assert (y2, x2) == (-1, -1)
    y3, _ = _farthest_from_contact(filled, dist, tie, 2, True, False, False, True)  # left (column 2) is empty too
    assert y3 == y


def test_committee_averages_members_on_their_columns_and_round_trips(tmp_path):
    from rps_perception.committee import ELMCommittee, MemberSpec, load_model

    rng = np.random.default_rng(11)
    x, y = rng.normal(size=(200, 9)), rng.choice(["r", "p", "s"], 200)
    specs = [MemberSpec("a", 0, 4, 40), MemberSpec("b", 4, 9, 60, n_components=3)]
    com = ELMCommittee(specs, alpha=1e-3, random_state=5).fit(x, y)
    alone = [ExtremeLearningMachine(40, 1e-3, random_state=5).fit(x[:, :4], y),
             ExtremeLearningMachine(60, 1e-3, random_state=6, n_components=3).fit(x[:, 4:], y)]  # fmt: skip
    mean = (alone[0].decision_function(x[:, :4]) + alone[1].decision_function(x[:, 4:])) / 2
    assert np.allclose(com.decision_function(x), mean, atol=1e-6)
    back = load_model(com.save(tmp_path / "c.npz"))
    assert isinstance(back, ELMCommittee) and [s.name for s in back.specs] == ["a", "b"]
    assert np.array_equal(back.decision_function(x), com.decision_function(x))
    assert isinstance(load_model(alone[0].save(tmp_path / "e.npz")), ExtremeLearningMachine)  # single ELM files
    with pytest.raises(ValueError, match="expected 9 features"):
        com.decision_function(x[:, :5])
    with pytest.raises(ValueError, match="columns"):
        MemberSpec("empty", 3, 3, 10)


def test_joint_output_layer_is_the_least_squares_optimum_over_all_members_units(tmp_path):
    from rps_perception.committee import ELMCommittee, MemberSpec, load_model
    from rps_perception.elm import ExtremeLearningMachine

    rng = np.random.default_rng(21)
    x = rng.normal(size=(400, 6)).astype(np.float32)
    y = np.where(x[:, 0] + x[:, 4] > 0.5, "r", np.where(x[:, 1] * x[:, 3] > 0, "p", "s"))  # needs both groups
    sw = rng.uniform(0.5, 2.0, 400)
    specs = [MemberSpec("a", 0, 3, 40), MemberSpec("b", 3, 6, 30)]
    joint = ELMCommittee(specs, alpha=1e-2, random_state=4, joint_output=True).fit(x, y, sample_weight=sw)
    mean = ELMCommittee(specs, alpha=1e-2, random_state=4).fit(x, y, sample_weight=sw)
    # each member keeps its own output layer: the one a separate fit of it gives
    for i, spec in enumerate(specs):
        alone = ExtremeLearningMachine(spec.n_hidden, 1e-2, random_state=4 + i).fit(x[:, spec.start : spec.stop], y,
                                                                                   sample_weight=sw)  # fmt: skip
        assert np.allclose(joint.members[i].output_weights_, alone.output_weights_, rtol=1e-3, atol=1e-4)
        assert np.allclose(joint.member_scores(i, x), mean.member_scores(i, x), rtol=1e-3, atol=1e-3)
    # the joint layer's scores are the sum over members of hidden units times their joint weights
    hidden = [joint.member_hidden(i, x) for i in range(2)]
    expect = hidden[0] @ joint.joint_weights_[0] + hidden[1] @ joint.joint_weights_[1]
    assert np.allclose(joint.decision_function(x), expect, atol=1e-5)
    # and it is the ridge optimum: the mean of the members' layers scores worse on the same objective
    h = np.concatenate(hidden, axis=1).astype(np.float64)
    targets = np.where(y[:, None] == joint.classes_[None, :], 1.0, -1.0)
    w = sw / sw.mean()
    ridge = 1e-2 * np.mean(np.sum(w[:, None] * h * h, axis=0))

    def objective(beta):
        return float(np.sum(w[:, None] * (h @ beta - targets) ** 2) + ridge * np.sum(beta**2))

    beta_joint = np.concatenate(joint.joint_weights_).astype(np.float64)
    beta_mean = np.concatenate([m.output_weights_ for m in joint.members]).astype(np.float64) / 2
    assert objective(beta_joint) < 0.98 * objective(beta_mean)
    assert (joint.predict(x) == y).mean() > (mean.predict(x) == y).mean()
    # saved and loaded: the same scores; a file without the joint layer is the mean again
    loaded = load_model(joint.save(tmp_path / "joint.npz"))
    assert loaded.joint_weights_ is not None and np.array_equal(loaded.decision_function(x), joint.decision_function(x))
    assert load_model(mean.save(tmp_path / "mean.npz")).joint_weights_ is None


def test_members_with_one_layer_seed_share_their_random_layer_in_memory(tmp_path):
    from rps_perception.committee import ELMCommittee, MemberSpec, load_model

    rng = np.random.default_rng(23)
    x = rng.normal(size=(300, 8)).astype(np.float32)
    y = np.where(x[:, 0] + x[:, 5] > 0, "r", np.where(x[:, 2] > 0.3, "p", "s"))
    specs = [MemberSpec("a", 0, 4, 30), MemberSpec("b", 4, 8, 30, layer_seed=0), MemberSpec("c", 0, 4, 30)]
    com = ELMCommittee(specs, alpha=1e-2, random_state=3, joint_output=True).fit(x, y)
    a, b, c = com.members
    assert b.input_weights_ is a.input_weights_ and b.biases_ is a.biases_  # drawn alike: one array
    assert not np.array_equal(c.input_weights_, a.input_weights_)  # its own seed (3 + 2)
    alone = ExtremeLearningMachine(30, 1e-2, random_state=3).fit(x[:, 4:], y)  # seed 3 + 0, as member b
    assert np.array_equal(alone.input_weights_, b.input_weights_)
    back = load_model(com.save(tmp_path / "shared.npz"))
    assert back.members[1].input_weights_ is back.members[0].input_weights_
    assert back.specs[1].layer_seed == 0 and back.specs[2].layer_seed is None
    assert np.array_equal(back.decision_function(x), com.decision_function(x))


def test_members_sharing_a_layer_are_taken_together_with_the_same_activations():
    from rps_perception.committee import ELMCommittee, MemberSpec

    rng = np.random.default_rng(26)
    x = rng.normal(size=(300, 12)).astype(np.float32)
    y = np.where(x[:, 0] - x[:, 7] > 0, "r", np.where(x[:, 3] > 0.2, "p", "s"))
    mirror = (1, 0, 3, 2, 5, 4)
    specs = [MemberSpec("a", 0, 6, 40, n_components=4, mirror=mirror),
             MemberSpec("b", 6, 12, 40, n_components=4, mirror=mirror, layer_seed=0),
             MemberSpec("c", 0, 6, 40, n_components=4, mirror=mirror)]  # fmt: skip
    com = ELMCommittee(specs, alpha=1e-2, random_state=2, joint_output=True).fit(x, y)
    assert all(m.pairs_mirror for m in com.members)
    for rows in (x[:1], x[5:6], x[:3], x[7:11], x[:5]):  # one product up to PAIRED_ROWS, then apart
        together = com.members_hidden([0, 1, 2], rows)
        for i, h in enumerate(together):
            assert h.shape == (len(rows), 40)
            np.testing.assert_allclose(h, com.member_hidden(i, rows), atol=1e-5)
            spec, member = com.specs[i], com.members[i]  # the mean over the rows and their mirror images
            plain = rows[:, spec.start : spec.stop]
            mirrored = plain[:, list(mirror)]
            ref = (np.tanh((plain - member.mean_) / member.scale_ @ member.projection_ @ member.input_weights_
                           + member.biases_)
                   + np.tanh((mirrored - member.mean_) / member.scale_ @ member.projection_ @ member.input_weights_
                             + member.biases_)) / 2  # fmt: skip
            np.testing.assert_allclose(h, ref, atol=1e-4)


def test_largest_components_are_opencvs_regions_in_its_order():
    from rps_perception.image_kernels import largest_components

    rng = np.random.default_rng(27)
    for trial in range(300):
        h, w = (int(v) for v in rng.integers(1, 45, 2))
        mask = (rng.random((h, w)) < rng.uniform(0.05, 0.7)).astype(np.uint8)
        if trial % 3 == 0:  # blobs of equal size: ties in area
            mask = np.zeros((h, w), np.uint8)
            for _ in range(int(rng.integers(1, 6))):
                y, x = int(rng.integers(0, h)), int(rng.integers(0, w))
                mask[y : y + 2, x : x + 2] = 1
        max_regions, min_area = int(rng.integers(1, 6)), int(rng.integers(1, 4))
        n, labels, st, _ = cv2.connectedComponentsWithStatsWithAlgorithm(mask, 8, cv2.CV_32S, cv2.CCL_GRANA)
        order = [lab for lab in np.argsort(-st[1:, 4], kind="stable")[:max_regions] + 1 if st[lab, 4] >= min_area]
        picked, stats = largest_components(mask, max_regions, min_area)
        assert stats.tolist() == [st[lab].tolist() for lab in order]
        for k, lab in enumerate(order, start=1):
            assert np.array_equal(picked == k, labels == lab)
        assert np.count_nonzero(picked) == sum(int(st[lab, 4]) for lab in order)


def test_linear_warp_is_opencvs_warp_affine_to_the_bit():
    from rps_perception.features import _patch_pair
    from rps_perception.image_kernels import warp_linear

    rng = np.random.default_rng(28)
    src = rng.integers(0, 256, (120, 160), dtype=np.uint8)
    for trial in range(200):
        a, s = rng.uniform(0, 2 * np.pi), rng.uniform(0.2, 3.0)
        m = np.array([[s * np.cos(a), s * np.sin(a), rng.uniform(-200, 100)],
                      [-s * np.sin(a), s * np.cos(a), rng.uniform(-200, 100)]])  # fmt: skip
        if trial % 10 == 0:  # whole-pixel shifts, and patches reaching past the frame's edge
            m = np.array([[1.0, 0.0, -float(rng.integers(-20, 150))], [0.0, 1.0, -float(rng.integers(-20, 110))]])
        ref = cv2.warpAffine(src, m, (64, 64), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        assert np.array_equal(warp_linear(src, m, 64), ref)
        pair = _patch_pair(src, m, 32)
        assert np.array_equal(pair[:, :32], cv2.resize(ref, (32, 32), interpolation=cv2.INTER_AREA))
        assert np.array_equal(pair[:, 32:], ref[16:48, 16:48])


def test_count_parts_counts_what_opencv_labels():
    from rps_perception.image_kernels import count_parts

    rng = np.random.default_rng(24)
    for _ in range(100):
        img = (rng.random(tuple(int(v) for v in rng.integers(1, 40, 2))) < rng.uniform(0.05, 0.7)).astype(np.uint8)
        assert count_parts(img) == cv2.connectedComponents(img, connectivity=8)[0] - 1


def _claim_four_columns(header: dict, arrays: dict) -> None:
    header["members"][1]["spec"]["start"] = 2  # member b now claims 4 columns but was fitted on 3


def _cut_joint_layer(header: dict, arrays: dict) -> None:
    arrays["joint1"] = arrays["joint1"][:10]  # member b's rows of the joint layer, cut short


@pytest.mark.parametrize(
    "joint, spoil, spoiled, drop, dropped",
    [(False, _claim_four_columns, "does not fit columns", "m1.output_weights_", "missing"),
     (True, _cut_joint_layer, "joint output layer", "joint1", "joint1")],
)  # fmt: skip
def test_committee_file_that_does_not_fit_together_is_refused(tmp_path, joint, spoil, spoiled, drop, dropped):
    from rps_perception.committee import ELMCommittee, MemberSpec, load_model

    rng = np.random.default_rng(12)
    x, y = rng.normal(size=(60, 6)), rng.choice(["r", "p"], 60)
    com = ELMCommittee([MemberSpec("a", 0, 3, 20), MemberSpec("b", 3, 6, 20)], joint_output=joint)
    with np.load(com.fit(x, y).save(tmp_path / "c.npz")) as data:
        header = json.loads(str(data["header"]))
        arrays = {k: data[k] for k in data.files if k != "header"}
    good_header, good = json.loads(json.dumps(header)), dict(arrays)
    spoil(header, arrays)
    np.savez(tmp_path / "bad.npz", header=np.array(json.dumps(header)), **arrays)
    with pytest.raises(ModelFileError, match=spoiled):
        load_model(tmp_path / "bad.npz")
    del good[drop]
    np.savez(tmp_path / "short.npz", header=np.array(json.dumps(good_header)), **good)
    with pytest.raises(ModelFileError, match=dropped):
        load_model(tmp_path / "short.npz")


@pytest.mark.parametrize("relook", [0.0, 1.2])
def test_threshold_check_replays_what_classify_answers(relook):
    import math

    import thresholds  # bench/thresholds.py

    from rps_perception import classifier

    clf = GestureClassifier(relook_margin=relook)
    table, answers = [], []
    for i, c in enumerate(["rock", "paper", "scissors", "none"] * 5):
        img = render_scene(c, scene_rng(95, i)).image
        table.append(thresholds.frame_scores(clf, img, c))
        answers.append(clf.classify(img).label)
    skip, screen = classifier.SPLIT_SKIP_MARGIN, classifier.SHAPE_SCREEN_MARGIN
    shipped = [thresholds.replay(clf, f, skip, screen)[0] for f in table]
    assert shipped == answers
    assert any(len(f.looks) > 1 for f in table)  # some frames were looked at again through a retry box

    def every_candidate(f):  # every candidate of every look scored and described, none screened
        answers = []
        for look in f.looks:
            label, k, margin, _ = clf.decide_scores(look.full)
            part = k is not None and k >= look.n_regions
            answers.append(classifier.GestureResult(label, margin, part=part))
        return clf.choose(answers[0], answers[1:]).label if answers else "none"

    every = [thresholds.replay(clf, f, math.inf, -math.inf) for f in table]
    assert [e[0] for e in every] == [every_candidate(f) for f in table]
    assert all(e[3] == 0 for e in every) and any(e[1] for e in every)
    assert all(1 <= e[4] <= len(f.looks) for e, f in zip(every, table, strict=True) if f.looks)
    rows = thresholds.sweep(clf, table, [skip], [screen])
    right = [a == t.label for a, t in zip(answers, table, strict=True)]
    assert len(rows) == 2 and rows[0]["accuracy"] == np.mean(right)
    assert 0 < rows[0]["screened_share"] < 1 and rows[1]["screened_share"] == 0 and rows[1]["splits_per_frame"] > 0
    assert rows[0]["looks_per_frame"] > 1


def test_hand_margins_kernel_matches_numpy_with_ties_and_without_a_none_class():
    from rps_perception.classifier import _hand_margins

    rng = np.random.default_rng(23)
    for n in (0, 1, 4, 30):
        scores = rng.normal(size=(n, 4)).astype(np.float32)
        if n:
            scores[::2, 2] = scores[::2, 0]  # ties: the first hand column wins
        for hand, none in (([0, 1, 2], 3), ([1, 3], 0), ([0, 1, 2], -1)):
            cls, margin = _hand_margins(scores, np.array(hand, np.int64), none)
            best = np.asarray(hand)[np.argmax(scores[:, hand], axis=1)]
            expect = scores[np.arange(n), best] - (scores[:, none] if none >= 0 else 0)
            assert np.array_equal(cls, best) and np.array_equal(margin, expect) and margin.dtype == np.float32


def test_ridge_solve_in_float32_with_refinement_equals_the_float64_solve(monkeypatch):
    import scipy.linalg
    from rps_perception.elm import ridge_solve

    from rps_perception import elm

    exact_solve = scipy.linalg.solve

    def no_fallback(*args, **kwargs):
        raise AssertionError("the float64 fallback was used on a well-posed system")

    rng = np.random.default_rng(24)
    h = np.tanh(rng.normal(size=(600, 150)) + 0.5 * rng.normal(size=(600, 1)))  # correlated units
    gram, rhs = h.T @ h, h.T @ np.sign(rng.normal(size=(600, 4)))
    for alpha in (1e-2, 1e-5):
        a = gram + (alpha * np.mean(np.diag(gram)) + 1e-10) * np.eye(150)
        exact = exact_solve(a, rhs, assume_a="pos")
        monkeypatch.setattr(elm.scipy.linalg, "solve", no_fallback)
        got = ridge_solve(gram, rhs, alpha)
        monkeypatch.undo()
        assert got.dtype == np.float32 and np.allclose(got, exact, rtol=1e-5, atol=1e-6 * np.abs(exact).max())
    # not positive definite (an indefinite "Gram" matrix): the float64 fallback still solves it
    sym = rng.normal(size=(20, 20))
    sym = sym + sym.T
    b = rng.normal(size=(20, 2))
    solved = ridge_solve(sym, b, 0.0).astype(np.float64)
    assert np.allclose((sym + 1e-10 * np.eye(20)) @ solved, b, atol=1e-4)


def test_elm_mirror_makes_the_hidden_layer_blind_to_the_mirror_image(tmp_path):
    rng = np.random.default_rng(31)
    mirror = (1, 0, 3, 2, 4)  # inputs 0 <-> 1 and 2 <-> 3 swap in the mirror image; 4 stays
    x = rng.normal(size=(300, 5)).astype(np.float32)
    twin = x[:, list(mirror)]
    symmetric = np.where(x[:, 0] + x[:, 1] > 0, "a", "b")  # the same for a sample and its mirror image
    chiral = np.where(x[:, 0] > x[:, 1], "a", "b")  # flips with the mirror image
    for n_components in (None, 3):
        elm = ExtremeLearningMachine(80, 1e-3, random_state=2, n_components=n_components, mirror=mirror)
        elm.fit(x, symmetric)
        assert np.allclose(elm.hidden(x), elm.hidden(twin), atol=1e-6)
        assert (elm.predict(x) == symmetric).mean() > 0.95
        loaded = ExtremeLearningMachine.load(elm.save(tmp_path / "m.npz"))
        assert loaded.mirror == mirror and np.array_equal(loaded.decision_function(x), elm.decision_function(x))
    # what tells a sample from its mirror image cannot be learnt with the mirror, and can without
    # (on fresh samples: with as many units as this, a fit can learn some of any labels by heart)
    blind = ExtremeLearningMachine(80, 1e-3, random_state=2, mirror=mirror).fit(x, chiral)
    sees = ExtremeLearningMachine(80, 1e-3, random_state=2).fit(x, chiral)
    fresh = rng.normal(size=(1000, 5)).astype(np.float32)
    truth = np.where(fresh[:, 0] > fresh[:, 1], "a", "b")
    assert (blind.predict(fresh) == truth).mean() < 0.6 < 0.9 < (sees.predict(fresh) == truth).mean()


def test_elm_mirror_in_blocks_of_rows_equals_all_rows_at_once(monkeypatch):
    from rps_perception import elm as elm_module

    rng = np.random.default_rng(32)
    x, y = rng.normal(size=(50, 4)).astype(np.float32), rng.choice(["a", "b"], 50)
    model = ExtremeLearningMachine(30, random_state=1, n_components=3, mirror=(3, 2, 1, 0)).fit(x, y)
    whole = model.hidden(x)
    monkeypatch.setattr(elm_module, "MIRROR_BLOCK", 7)  # 50 rows: 7 full blocks and one of 1
    assert np.allclose(model.hidden(x), whole, atol=1e-6)
    manual = [np.tanh((r @ model._in_map + model._in_offset) @ model.input_weights_ + model.biases_) for r in
              (x, x[:, [3, 2, 1, 0]])]  # fmt: skip
    assert np.allclose(whole, (manual[0] + manual[1]) / 2, atol=1e-5)


@pytest.mark.parametrize(
    "mirror, fault",
    [((0, 0, 1), "permutation"), ((1, 2, 0), "own inverse"), ((), "non-empty"), ((0.0, 1.0), "ints")],
)
def test_elm_refuses_a_mirror_that_is_not_one(mirror, fault):
    with pytest.raises(ValueError, match=fault):
        ExtremeLearningMachine(10, mirror=mirror)


def test_elm_refuses_a_mirror_of_the_wrong_length(tmp_path):
    x, y = np.random.default_rng(1).normal(size=(40, 4)), np.array(["a", "b"] * 20)
    with pytest.raises(ValueError, match="mirror maps 2 inputs, x has 4"):
        ExtremeLearningMachine(10, mirror=(1, 0)).fit(x, y)
    model = ExtremeLearningMachine(10, mirror=(1, 0, 2, 3)).fit(x, y)
    with np.load(model.save(tmp_path / "m.npz")) as data:
        header = json.loads(str(data["header"]))
        arrays = {k: data[k] for k in data.files if k != "header"}
    header["mirror"] = [1, 0]
    np.savez(tmp_path / "bad.npz", header=np.array(json.dumps(header)), **arrays)
    with pytest.raises(ModelFileError, match="mirror maps 2 inputs"):
        ExtremeLearningMachine.load(tmp_path / "bad.npz")
    header["mirror"] = [1, 2, 0, 3]
    np.savez(tmp_path / "bad.npz", header=np.array(json.dumps(header)), **arrays)
    with pytest.raises(ModelFileError, match="own inverse"):
        ExtremeLearningMachine.load(tmp_path / "bad.npz")


def test_committee_members_keep_their_mirror_and_older_files_load(tmp_path):
    from rps_perception.committee import ELMCommittee, MemberSpec, load_model

    rng = np.random.default_rng(13)
    x, y = rng.normal(size=(120, 6)).astype(np.float32), rng.choice(["r", "p", "s"], 120)
    specs = [MemberSpec("a", 0, 2, 20), MemberSpec("b", 2, 6, 30, mirror=[1, 0, 3, 2])]
    assert specs[1].mirror == (1, 0, 3, 2)  # a list (as from a file) is kept as a tuple
    com = ELMCommittee(specs, random_state=3, joint_output=True).fit(x, y)
    assert com.members[1].mirror == (1, 0, 3, 2) and com.members[0].mirror is None
    twin = x.copy()
    twin[:, 2:] = x[:, [3, 2, 5, 4]]  # member b's columns mirrored: the scores do not change
    assert np.allclose(com.decision_function(twin), com.decision_function(x), atol=1e-5)
    back = load_model(com.save(tmp_path / "c.npz"))
    assert back.specs == com.specs and np.array_equal(back.decision_function(x), com.decision_function(x))
    with pytest.raises(ValueError, match="the mirror maps 2 of its 4 columns"):
        MemberSpec("c", 2, 6, 30, mirror=(1, 0))
    # a committee file from before the mirror (version 2: no mirror anywhere) still loads
    plain = ELMCommittee([MemberSpec("a", 0, 2, 20), MemberSpec("b", 2, 6, 30)], joint_output=True).fit(x, y)
    with np.load(plain.save(tmp_path / "p.npz")) as data:
        header = json.loads(str(data["header"]))
        arrays = {k: data[k] for k in data.files if k != "header"}
    header["version"] = 2
    for m in header["members"]:
        del m["spec"]["mirror"], m["elm"]["mirror"]
        m["elm"]["version"] = 2
    np.savez(tmp_path / "v2.npz", header=np.array(json.dumps(header)), **arrays)
    old = load_model(tmp_path / "v2.npz")
    assert old.specs == plain.specs and np.array_equal(old.decision_function(x), plain.decision_function(x))


def test_hog_mirror_is_the_hog_of_the_mirrored_patch():
    from rps_perception import features

    rng = np.random.default_rng(5)
    patch = cv2.GaussianBlur(rng.integers(0, 256, (32, 32), np.uint8), (7, 7), 0)
    mirror = np.array(features.HOG_MIRROR)
    assert np.array_equal(mirror[mirror], np.arange(len(mirror)))
    hog = features._HOG
    # exact for the same descriptor without its Gaussian block window (a flat one)
    flat = cv2.HOGDescriptor(hog.winSize, hog.blockSize, hog.blockStride, hog.cellSize, hog.nbins, 1, 1e4)
    assert features.hog_mirror(flat) == features.HOG_MIRROR
    ours, theirs = flat.compute(patch).ravel(), flat.compute(np.ascontiguousarray(patch[:, ::-1])).ravel()
    assert np.allclose(ours[mirror], theirs, atol=1e-5) and not np.allclose(ours, theirs, atol=1e-2)
    # close with OpenCV's window, which sits half a pixel off the block's centre
    ours, theirs = hog.compute(patch).ravel(), hog.compute(np.ascontiguousarray(patch[:, ::-1])).ravel()
    assert np.median(np.abs(ours[mirror] - theirs)) < 0.3 * np.median(np.abs(ours - theirs))


@pytest.mark.parametrize("shape", [(240, 320, 3), (120, 160, 3), (241, 321, 3), (64, 48)])
def test_half_frame_is_the_area_average(shape):
    from rps_perception.classifier import half_frame

    rng = np.random.default_rng(sum(shape))
    frame = rng.integers(0, 256, shape, np.uint8)  # noise: every rounding case of a 2x2 mean occurs
    size = (round(shape[1] * 0.5), round(shape[0] * 0.5))
    assert np.array_equal(half_frame(frame), cv2.resize(frame, size, interpolation=cv2.INTER_AREA))


def test_a_fit_sees_a_share_of_the_none_examples_weighted_up_and_all_of_a_few(monkeypatch):
    from rps_perception import training

    rng = np.random.Generator(np.random.PCG64(3))
    y = np.array(["rock"] * 3000 + ["none"] * 12000 + ["paper"] * 3000)
    weights = training.class_weights(y)
    keep, taken = training._some_of_none(y, weights, 0.5, rng)
    assert keep[y != "none"].all() and 5600 < np.count_nonzero(keep & (y == "none")) < 6400
    assert np.allclose(taken, np.where(y == "none", weights * 2, weights)[keep])
    # the classes' total weights are about what they were with every row
    for c in ("rock", "none"):
        assert abs(taken[y[keep] == c].sum() / weights[y == c].sum() - 1) < 0.03
    # never fewer than MIN_NONE_ROWS none examples while there are that many; a small set keeps all
    monkeypatch.setattr(training, "MIN_NONE_ROWS", 9000)
    keep, taken = training._some_of_none(y, weights, 0.5, rng)
    assert 8700 < np.count_nonzero(keep & (y == "none")) < 9300
    few = np.array(["rock"] * 30 + ["none"] * 120)
    keep, taken = training._some_of_none(few, training.class_weights(few), 0.5, rng)
    assert keep.all() and np.array_equal(taken, training.class_weights(few))
    with pytest.raises(ValueError, match="none_share"):
        training.fit([training.Sample("a.png", "none", np.zeros((1, 3)), np.zeros((1, 4)))], none_share=0.0)


def test_graph_segments_cut_a_mask_along_colour_edges_and_never_leave_it():
    from rps_perception.graph_segments import segment_mask

    img = np.zeros((40, 60, 3), np.float32)
    img[:, :30] = (200, 150, 120)  # a wall
    img[:, 30:] = (150, 100, 80)  # a hand of another tone, touching it
    img[10, 10] = (210, 160, 130)  # a speck on the wall: merged into it (min_size)
    mask = np.ones((40, 60), np.uint8)
    mask[:, 58:] = 0
    mask[20, :] = 0  # a gap the segments may not cross
    for eight in (False, True):
        labels, stats, first = segment_mask(img, mask, 300.0, 10, eight)
        assert (labels[mask == 0] == 0).all()
        parts = {(int(labels[5, 5]), int(labels[5, 40])), (int(labels[30, 5]), int(labels[30, 40]))}
        assert len({v for p in parts for v in p}) == 4, "two tones on each side of the gap: four segments"
        assert len(stats) == 4
        for j, (x, y, w, h, area) in enumerate(stats.tolist(), start=1):
            ys, xs = np.nonzero(labels == j)
            assert (x, y, w, h, area) == (xs.min(), ys.min(), np.ptp(xs) + 1, np.ptp(ys) + 1, len(xs))
            assert first[j - 1] == np.flatnonzero(labels.ravel() == j)[0]
        assert labels[0, 0] == 1 and labels[0, 30] == 2, "numbered in the order a row scan meets them"
    # a smooth gradient is one segment at a large k, many at a tiny one
    ramp = np.repeat(np.linspace(0, 120, 60, dtype=np.float32)[None, :, None], 40, 0).repeat(3, 2)
    assert len(segment_mask(ramp, np.ones((40, 60), np.uint8), 500.0, 1, False)[1]) == 1
    assert len(segment_mask(ramp, np.ones((40, 60), np.uint8), 0.5, 1, False)[1]) > 10


def test_dark_gain_brightens_dark_frames_only_and_is_capped():
    from rps_perception import classifier

    grey = np.full((120, 160), 40, np.uint8)
    assert classifier.dark_gain(grey) == pytest.approx(classifier.DARK_LUMA / 40)
    assert classifier.dark_gain(np.full((120, 160), 100, np.uint8)) == 0.0  # not dark
    assert classifier.dark_gain(np.zeros((120, 160), np.uint8)) == classifier.DARK_MAX_GAIN  # black: capped
    edge = classifier.DARK_LUMA / classifier.DARK_MIN_GAIN
    assert classifier.dark_gain(np.full((4, 4), int(edge) + 1, np.uint8)) == 0.0
    assert classifier.dark_gain(np.full((4, 4), int(edge) - 1, np.uint8)) > classifier.DARK_MIN_GAIN


def test_a_dark_frame_is_looked_at_brightened_last_and_a_bright_one_is_not():
    from rps_tutor_sim.hand_renderer import render_scene, scene_rng

    from rps_perception import classifier

    scene = render_scene("paper", scene_rng(3, 1)).image
    dark = dimmer(scene, 0.3)
    plain = GestureClassifier(dark_look=False, balance_look=False)
    lit = GestureClassifier(balance_look=False)
    n_plain, n_lit = len(list(plain.looks(dark))), len(list(lit.looks(dark)))
    assert n_lit > n_plain  # the brightened looks come after every other
    for a, b in zip(plain.looks(dark), lit.looks(dark), strict=False):
        assert classifier.same_regions(a, b)  # the earlier looks are unchanged
    bright = np.full_like(scene, 200)
    assert len(list(lit.looks(bright))) == len(list(plain.looks(bright)))


def test_cast_gains_balance_a_tinted_frame_and_leave_a_grey_one():
    from rps_perception import classifier

    assert classifier.cast_gains(np.full((60, 80, 3), 120, np.uint8)) is None
    tinted = np.zeros((60, 80, 3), np.uint8)
    tinted[:] = (150, 120, 90)
    gains = classifier.cast_gains(tinted)
    assert gains is not None
    np.testing.assert_allclose(np.array([150, 120, 90]) * gains, 120, rtol=1e-4)  # every channel to the mean
    slight = np.full((60, 80, 3), 120, np.uint8)
    slight[..., 0] = 125  # a log gain of 0.03: under CAST_MIN
    assert classifier.cast_gains(slight) is None


def test_a_cast_frame_gets_the_balance_look_last_and_a_grey_one_does_not():
    from rps_perception import classifier

    photo = fit_to_camera(read_rgb(Path(__file__).parent / "data" / "real_photos" / "paper" / "handDst.jpg"))
    green = tinted(photo, CASTS["green"])
    assert classifier.cast_gains(green) is not None
    plain = GestureClassifier(balance_look=False)
    lit = GestureClassifier()
    looks_plain, looks_lit = list(plain.looks(green)), list(lit.looks(green))
    assert len(looks_lit) == len(looks_plain) + 1  # the balanced look comes after every other
    assert all(classifier.same_regions(a, b) for a, b in zip(looks_plain, looks_lit, strict=False))
    assert plain.classify(green).label == "none" and lit.classify(green).label == "paper"
    grey = np.full_like(photo, 128)
    assert len(list(lit.looks(grey))) == len(list(plain.looks(grey)))


def test_dimmer_scales_every_channel_and_checks_its_factor():
    rgb = np.array([[[200, 101, 3]]], np.uint8)
    assert dimmer(rgb, 0.5).tolist() == [[[100, 50, 2]]]  # rounded, half to even as OpenCV does
    same = dimmer(rgb, 1.0)
    assert same.tolist() == rgb.tolist() and same is not rgb
    for bad in (0.0, 1.5, -1.0):
        with pytest.raises(ValueError, match="factor"):
            dimmer(rgb, bad)


def test_tinted_scales_each_channel_by_its_gain_and_clips():
    rgb = np.array([[[200, 101, 3]]], np.uint8)
    assert tinted(rgb, (1.5, 0.5, 1.0)).tolist() == [[[255, 50, 3]]]  # clipped, rounded half to even
    same = tinted(rgb, CASTS["neutral"])
    assert same.tolist() == rgb.tolist() and same is not rgb


def test_segment_look_finds_a_hand_merged_with_a_wall_of_another_skin_tone():
    from rps_perception import classifier

    small = np.zeros((120, 160, 3), np.uint8)
    small[:] = (225, 175, 140)  # a skin-coloured wall: the default box takes all of it
    cv2.circle(small, (80, 60), 18, (150, 95, 70), -1)  # a darker palm on it
    ycrcb = cv2.cvtColor(small, cv2.COLOR_RGB2YCrCb)
    assert filtered_mask(small).all(), "wall and palm are one skin region"
    look = classifier.segment_look(small, ycrcb)
    assert not look.split
    areas = sorted(r.area for r in look.regions)
    disc = int((cv2.circle(np.zeros((120, 160), np.uint8), (80, 60), 18, 1, -1) > 0).sum())
    assert len(areas) == 2 and abs(areas[0] - disc) <= 4 and areas[0] + areas[1] == 120 * 160
    flat = np.zeros_like(small)
    flat[:] = (225, 175, 140)  # a wall alone is left whole: no segment (the first look had it)
    assert classifier.segment_look(flat, cv2.cvtColor(flat, cv2.COLOR_RGB2YCrCb)).regions == []
    blank = np.zeros_like(small)  # no skin: no segment
    assert classifier.segment_look(blank, cv2.cvtColor(blank, cv2.COLOR_RGB2YCrCb)).regions == []
