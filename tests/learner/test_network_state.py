"""Threshold adaptation, determinism, save/resume, refusal of bad state files, pathways."""

import ast
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from rps_learner.network import RCHPNetwork, StateFileError
from rps_learner.params import LearnerParams
from source_imports import imported_modules

ROOT = Path(__file__).resolve().parents[2]


def drive(net: RCHPNetwork, steps: int, seed: int = 0) -> None:
    """A protocol-like drive: inputs and feedback switching, occasional rewards."""
    rng = np.random.default_rng(seed)
    done = 0
    while done < steps:
        net.set_input(int(rng.integers(9)) if rng.random() < 0.5 else None)
        net.set_action_feedback(int(rng.integers(3)) if rng.random() < 0.5 else None)
        n = int(rng.integers(1, 8))
        r = np.zeros(n)
        r[0] = rng.choice([-1.0, 0.0, 1.0])
        net.advance(n, r)
        done += n


def test_theta_hi_rises_when_correlations_are_too_common():
    net = RCHPNetwork(seed=0)
    net.set_thresholds(0.0, -0.1)  # every positive product counts: far above 2.5 %/s
    net.set_input(0)
    rec = net.advance(100)
    eta_dt = 0.002 * 0.2
    steps = np.diff(rec.thresholds[:, 0])
    assert np.all(steps >= -1e-15)
    assert rec.thresholds[-1, 0] > 0.0
    np.testing.assert_allclose(steps[steps > 0], eta_dt, rtol=1e-9)


def test_thresholds_relax_when_events_are_too_rare():
    net = RCHPNetwork(replace(LearnerParams(), noise=0.0), seed=0)
    net.set_thresholds(0.5, -0.5)  # nothing correlates in a silent network
    rec = net.advance(50)
    eta_dt = 0.002 * 0.2
    assert rec.thresholds[-1, 0] == pytest.approx(0.5 - 50 * eta_dt)
    assert rec.thresholds[-1, 1] == pytest.approx(-0.5 + 50 * eta_dt)
    assert rec.counts.sum() == 0


def test_fixed_thresholds_do_not_move():
    net = RCHPNetwork(seed=0)
    net.set_thresholds(0.01, -0.01, adapt=False)
    net.set_input(2)
    rec = net.advance(60)
    assert np.all(rec.thresholds == [0.01, -0.01])


def test_rates_are_percent_of_plastic_synapses_per_second():
    net = RCHPNetwork(seed=0)
    net.set_input(0)
    rec = net.advance(50)  # exactly the 10 s window
    corr, decorr = net.rates()
    assert corr == pytest.approx(rec.counts[:, 0].sum() / net.n_plastic / 10.0 * 100.0)
    assert decorr == pytest.approx(rec.counts[:, 1].sum() / net.n_plastic / 10.0 * 100.0)


def test_same_seed_same_run_bit_for_bit_and_other_seed_differs():
    a, b, c = RCHPNetwork(seed=5), RCHPNetwork(seed=5), RCHPNetwork(seed=6)
    for net in (a, b, c):
        drive(net, 300)
    assert np.array_equal(a.w, b.w) and np.array_equal(a.c, b.c) and np.array_equal(a.v, b.v)
    assert a.thresholds == b.thresholds
    assert not np.array_equal(a.w, c.w)


def test_compiling_the_kernel_changes_nothing_and_the_run_goes_on_as_without():
    from rps_learner import rchp

    warmed, plain = RCHPNetwork(seed=3), RCHPNetwork(seed=3)
    drive(warmed, 50, seed=1)
    drive(plain, 50, seed=1)
    before = warmed.state_digest()
    warmed.compile_kernels()
    assert warmed.state_digest() == before and rchp.advance.signatures  # compiled, state untouched
    drive(warmed, 300, seed=2)  # the random draws too: no number was drawn for the 0 steps
    drive(plain, 300, seed=2)
    assert warmed.state_digest() == plain.state_digest()


def test_save_and_resume_continue_bit_for_bit(tmp_path):
    ref = RCHPNetwork(seed=11)
    drive(ref, 200, seed=1)
    path = ref.save(tmp_path / "state.npz")
    resumed = RCHPNetwork.load(path)
    drive(ref, 250, seed=2)
    drive(resumed, 250, seed=2)
    for name in ("w", "c", "v", "v_prev", "fstate", "istate", "fifo_corr", "fifo_decorr"):
        assert np.array_equal(getattr(ref, name), getattr(resumed, name)), name
    assert ref.rng.bit_generator.state == resumed.rng.bit_generator.state
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


def test_save_keeps_active_input_and_feedback(tmp_path):
    net = RCHPNetwork(seed=2)
    net.set_input(3)
    net.set_action_feedback(1)
    back = RCHPNetwork.load(net.save(tmp_path / "s.npz"))
    assert back.active_input == 3 and back.active_action == 1
    assert np.array_equal(back.S, net.S)


def test_damaged_or_foreign_state_files_are_refused(tmp_path):
    good = RCHPNetwork(seed=0).save(tmp_path / "good.npz")
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:1000])
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.arange(3))
    text = tmp_path / "text.npz"
    text.write_text("hello")
    for path, message in ((truncated, "not a learner state file"), (foreign, "no 'meta'"),
                          (text, "not a learner state file")):  # fmt: skip
        with pytest.raises(StateFileError, match=message):
            RCHPNetwork.load(path)


def test_state_with_nan_weights_is_refused(tmp_path):
    net = RCHPNetwork(seed=0)
    net.w[5] = np.nan
    with pytest.raises(StateFileError, match="NaN"):
        RCHPNetwork.load(net.save(tmp_path / "nan.npz"))


def test_pathways_are_mean_weights_of_existing_synapses():
    net = RCHPNetwork(seed=4)
    rng = np.random.default_rng(0)
    net.w[net.plastic] = rng.random(net.n_plastic)
    pw = net.pathways()
    k, a = 7, 1
    sel = np.isin(net.pre, net.input_groups[k]) & np.isin(net.post, net.output_groups[a])
    assert 150 < sel.sum() < 350  # about 50 * 50 * 0.1 synapses
    assert pw[k, a] == pytest.approx(net.w[sel].mean())


def test_groups_are_disjoint_excitatory_and_of_size_50():
    net = RCHPNetwork(seed=9)
    groups = np.concatenate([net.input_groups, net.output_groups])
    assert groups.shape == (12, 50)
    assert len(np.unique(groups)) == 600
    assert np.all(net.excitatory[groups])


def test_connectivity_matches_the_paper():
    net = RCHPNetwork(seed=1)
    n = 800
    assert np.all(net.pre != net.post)
    assert abs(len(net.w) / (n * (n - 1)) - 0.1) < 0.005
    assert np.sum(net.excitatory) == 620


def test_parameter_out_of_range_is_named():
    with pytest.raises(ValueError, match="p_connect"):
        LearnerParams.from_mapping({"p_connect": 1.5})
    with pytest.raises(ValueError, match="unknown learner parameter.*bogus"):
        LearnerParams.from_mapping({"bogus": 1})


def test_learner_never_imports_the_rules():
    """Table I lives in rps_common.rules, beside the vocabulary the learner does use: the learner's
    source never imports it, and importing the learner does not load it, nor the simulator."""
    imports = imported_modules(ROOT / "src" / "rps_learner" / "rps_learner")
    banned = ("rps_common.rules", "rps_tutor_sim", "rps_experiments", "rps_session")
    assert not [name for name in imports if name.startswith(banned)], sorted(imports)
    from_common = [a.name for path in (ROOT / "src" / "rps_learner").rglob("*.py")
                   for node in ast.walk(ast.parse(path.read_text())) if isinstance(node, ast.ImportFrom)
                   and node.module == "rps_common" for a in node.names]  # fmt: skip
    assert "rules" not in from_common, from_common
    code = (
        "import sys, rps_learner.network, rps_learner.params, rps_learner.learner_loop; "
        f"print(any(m.startswith({banned!r}) for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
