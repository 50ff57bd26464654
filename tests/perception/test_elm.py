"""The extreme learning machine and the committee of members: fits, files, mirrors (no ROS)."""

import json

import cv2
import numpy as np
import pytest
from rps_perception.elm import ExtremeLearningMachine, ModelFileError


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
