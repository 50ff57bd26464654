"""The skin front end: skin filter, hand finder, features, the classifier and its looks (no ROS)."""

from pathlib import Path

import cv2
import numpy as np
import pytest
from drawn_shapes import canvas, draw_hand_shape
from rps_perception.classifier import GestureClassifier, default_model_path
from rps_perception.dataset import CASTS, dimmer, fit_to_camera, read_rgb, tinted
from rps_perception.features import N_FEATURES, candidate_features
from rps_perception.hand_finder import find_candidates
from rps_perception.skin_filter import SkinFilterParams, clean_mask, filtered_mask, skin_mask
from rps_tutor_sim.hand_renderer import SKIN_TONES, render_scene, scene_rng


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
    monkeypatch.setattr(
        classifier, "regions_of", lambda small, box, *a: boxes.append(box) or real_regions(small, box, *a)
    )  # noqa: E501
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


def test_a_cast_frame_gets_the_balance_look_last_and_a_grey_one_does_not():
    from rps_perception import classifier

    photo = fit_to_camera(read_rgb(Path(__file__).parents[1] / "data" / "real_photos" / "paper" / "handDst.jpg"))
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
