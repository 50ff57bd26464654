"""The compiled image kernels against OpenCV and numpy, to the bit or the ulp (no ROS)."""

import cv2
import numpy as np
import pytest
from drawn_shapes import draw_hand_shape
from rps_perception.features import candidate_features
from rps_perception.hand_finder import find_candidates
from rps_perception.skin_filter import filtered_mask
from rps_tutor_sim.hand_renderer import render_scene, scene_rng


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


@pytest.mark.parametrize("shape", [(240, 320, 3), (120, 160, 3), (241, 321, 3), (64, 48)])
def test_half_frame_is_the_area_average(shape):
    from rps_perception.classifier import half_frame

    rng = np.random.default_rng(sum(shape))
    frame = rng.integers(0, 256, shape, np.uint8)  # noise: every rounding case of a 2x2 mean occurs
    size = (round(shape[1] * 0.5), round(shape[0] * 0.5))
    assert np.array_equal(half_frame(frame), cv2.resize(frame, size, interpolation=cv2.INTER_AREA))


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
