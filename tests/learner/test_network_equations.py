"""One step of Eqs. 1-6 against values worked out by hand on a tiny network."""

import math
from dataclasses import replace

import numpy as np
import pytest
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams

TINY = replace(
    LearnerParams(), n_neurons=3, n_excitatory=2, p_connect=1.0, group_size=1, n_inputs=1, n_outputs=1,
    noise=0.0, gamma=0.5, lambda_=1.0, b=0.0, m_clip=10.0, trace_clip=10.0, rate_window=0.4,
    plastic_from_inhibitory=False,
)  # fmt: skip


def tiny_net(**overrides) -> RCHPNetwork:
    return RCHPNetwork(replace(TINY, **overrides), seed=0)


def syn(net: RCHPNetwork, j: int, i: int) -> int:
    """Index of synapse j -> i."""
    (q,) = np.flatnonzero((net.pre == j) & (net.post == i))
    return int(q)


def test_tiny_network_structure():
    net = tiny_net()
    assert len(net.w) == 6  # 3 x 3 minus self-connections
    # plastic: afferents of excitatory neurons 0, 1 from excitatory neurons only
    assert {(int(net.pre[q]), int(net.post[q])) for q in np.flatnonzero(net.plastic)} == {(0, 1), (1, 0)}
    np.testing.assert_array_equal(net.kappa, [1.0, 1.0, -5.0])
    # the paper's literal reading (the default): inhibitory afferents of excitatory cells plastic too
    both = tiny_net(plastic_from_inhibitory=True)
    plastic = {(int(both.pre[q]), int(both.post[q])) for q in np.flatnonzero(both.plastic)}
    assert plastic == {(0, 1), (1, 0), (2, 0), (2, 1)}
    assert both.w[syn(both, 2, 0)] == both.params.w_inh  # they start at the fixed value


def test_a_plastic_inhibitory_synapse_follows_eqs_1_to_3():
    net = tiny_net(plastic_from_inhibitory=True)
    q = syn(net, 2, 0)
    net.w[q] = 0.3
    net.v_prev[:] = [0.0, 0.0, 0.8]  # the inhibitory cell was active at t - dt ...
    net.v[:] = [0.5, 0.0, 0.0]  # ... and excitatory cell 0 is active at t: a rare correlation
    net.set_thresholds(0.1, -0.1)
    net.advance(1, reward=np.array([1.0]))
    m = 1.0  # lambda r, from m = 0
    c = 0.1  # +alpha
    assert net.c[q] == pytest.approx(c, abs=1e-12)
    assert net.w[q] == pytest.approx(0.3 + 0.2 * m * c, abs=1e-12)


def test_one_step_by_hand():
    net = tiny_net()
    w01, w10, w20, w21, w02, w12 = (syn(net, j, i) for j, i in ((0, 1), (1, 0), (2, 0), (2, 1), (0, 2), (1, 2)))
    net.w[[w01, w10, w20, w21, w02, w12]] = [0.5, 0.2, 0.1, 0.3, 0.4, 0.6]
    net.c[w01], net.c[w10] = 0.2, -0.1
    net.v_prev[:] = [0.9, 0.8, 0.0]  # v(t - dt)
    net.v[:] = [0.5, 0.25, 0.2]  # v(t)
    net.fstate[0] = 0.3  # m(t - dt)
    net.S[:] = [10.0, 0.0, 0.0]
    net.set_thresholds(0.1, -0.1)
    net.advance(1, reward=np.array([1.0]))

    dt = 0.2
    m = 0.3 * math.exp(-dt / 1.0) + 1.0 * 1.0  # Eq. 4: decay + lambda r
    assert net.modulation == pytest.approx(m, abs=1e-12)
    # Eq. 1: v_0(t-dt) v_1(t) = 0.9 * 0.25 = 0.225 > 0.1 -> +alpha; v_1(t-dt) v_0(t) = 0.4 > 0.1 -> +alpha
    c01 = 0.2 * math.exp(-dt / 4.0) + 0.1
    c10 = -0.1 * math.exp(-dt / 4.0) + 0.1
    assert net.c[w01] == pytest.approx(c01, abs=1e-12)
    assert net.c[w10] == pytest.approx(c10, abs=1e-12)
    # Eq. 3 (Euler, weight_dt = dt): w += dt m c
    assert net.w[w01] == pytest.approx(0.5 + 0.2 * m * c01, abs=1e-12)
    assert net.w[w10] == pytest.approx(0.2 + 0.2 * m * c10, abs=1e-12)
    # fixed synapses unchanged
    assert net.w[w20] == 0.1 and net.w[w02] == 0.4
    # Eq. 5 with w(t), v(t): u_0 = 0.2*0.25 + 0.1*0.2*(-5) + 10 ; u_1 = 0.5*0.5 + 0.3*0.2*(-5); u_2 = 0.4*0.5 + 0.6*0.25
    u = [0.05 - 0.1 + 10.0, 0.25 - 0.3, 0.2 + 0.15]
    # Eq. 6 without noise: tanh(gamma u) for u >= 0, else 0
    expected_v = [math.tanh(0.5 * u[0]), 0.0, math.tanh(0.5 * u[2])]
    np.testing.assert_allclose(net.v, expected_v, atol=1e-12)
    np.testing.assert_allclose(net.v_prev, [0.5, 0.25, 0.2])


def test_decorrelation_gives_negative_event():
    net = tiny_net()
    q = syn(net, 0, 1)
    net.v_prev[:] = [0.9, 0.0, 0.0]
    net.v[:] = [0.0, -0.2, 0.0]  # product -0.18 < theta_lo = -0.1
    net.set_thresholds(0.1, -0.1)
    rec = net.advance(1)
    assert net.c[q] == pytest.approx(-0.1)
    assert rec.counts[0].tolist() == [0, 1]


def test_noise_is_uniform_in_bounds():
    net = RCHPNetwork(replace(TINY, noise=0.1, n_neurons=200, n_excitatory=150, p_connect=0.0001), seed=3)
    net.w[:] = 0.0
    vs = []
    for _ in range(50):
        net.advance(1)
        vs.append(net.v.copy())
    vs = np.array(vs)
    assert vs.min() >= -0.1 and vs.max() <= 0.1
    assert vs.min() < -0.09 and vs.max() > 0.09
    assert abs(vs.mean()) < 0.01


def test_weights_saturate_in_zero_one():
    net = tiny_net()
    plastic = np.flatnonzero(net.plastic)
    net.w[plastic] = 0.95
    net.c[plastic] = 5.0
    net.fstate[0] = 5.0
    net.advance(3)
    np.testing.assert_array_equal(net.w[plastic], 1.0)
    net.fstate[0] = -5.0
    net.advance(3)
    np.testing.assert_array_equal(net.w[plastic], 0.0)


def test_modulation_and_traces_are_clipped():
    net = tiny_net(m_clip=0.5, trace_clip=0.25)
    net.v_prev[:] = 1.0
    net.v[:] = 1.0
    net.S[:] = 10.0
    net.set_thresholds(0.1, -0.1, adapt=False)
    net.advance(10, reward=np.full(10, 3.0))
    assert net.modulation == 0.5
    assert np.all(np.abs(net.c[net.plastic]) <= 0.25 + 1e-15)
    assert np.any(net.c[net.plastic] == 0.25)


def test_action_feedback_and_input_drive():
    net = RCHPNetwork(seed=1)
    net.set_input(4)
    net.set_action_feedback(2)
    assert np.all(net.S[net.input_groups[4]] == 10.0)
    assert np.all(net.S[net.output_groups[2]] == 1.0)
    assert net.S.sum() == pytest.approx(50 * 10.0 + 50 * 1.0)
    net.set_input(None)
    net.set_action_feedback(None)
    assert not net.S.any()
    with pytest.raises(ValueError, match="stimulus 9 out of range"):
        net.set_input(9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_rare_event_is_found_whatever_rows_the_kernel_skips(seed):
    """The kernel skips the event tests of rows whose extreme products cross no threshold; the
    traces after a step must equal Eqs. 1-2 applied to every plastic synapse."""
    p = replace(LearnerParams(), n_neurons=80, n_excitatory=62, group_size=4, trace_clip=10.0)
    net = RCHPNetwork(p, seed=seed)
    rng = np.random.default_rng(seed)
    # a few strongly active cells (rows with events), the rest at noise level (rows skipped)
    net.v_prev[:] = rng.uniform(-0.1, 0.1, p.n_neurons)
    net.v[:] = rng.uniform(-0.1, 0.1, p.n_neurons)
    net.v_prev[rng.choice(p.n_neurons, 8, replace=False)] = rng.uniform(0.5, 1.0, 8)
    net.v[rng.choice(p.n_neurons, 8, replace=False)] = rng.uniform(0.5, 1.0, 8)
    net.c[:] = rng.uniform(-0.5, 0.5, len(net.c))
    net.set_thresholds(0.2, -0.05)
    prod = net.v_prev[net.pre] * net.v[net.post]
    expected = net.c * math.exp(-p.dt / p.tau_c) + p.alpha * (prod > 0.2) - p.beta * (prod < -0.05)
    before_fixed = net.c[~net.plastic].copy()
    net.advance(1)
    np.testing.assert_array_equal(net.c[net.plastic], expected[net.plastic])
    np.testing.assert_array_equal(net.c[~net.plastic], before_fixed)  # fixed synapses keep no trace
    assert ((prod > 0.2) & net.plastic).any() and ((prod < -0.05) & net.plastic).any()


def test_a_step_where_every_plastic_synapse_has_an_event_misses_none():
    """Every plastic synapse of the paper's network has an event in one step (every row takes
    the kernel's event path): traces and weights are Eqs. 2-3 applied to each."""
    from rps_learner import rchp

    net = RCHPNetwork(seed=0)
    p = net.params
    net.v_prev[:] = 1.0
    net.v[:] = 1.0
    net.fstate[rchp.S_M] = 0.5 / math.exp(-p.dt / p.tau_m)  # m = 0.5 during the step
    net.set_thresholds(0.5, -0.5, adapt=False)
    w0 = net.w.copy()
    rec = net.advance(1)
    plastic = net.plastic
    assert rec.counts[0, 0] == net.n_plastic
    np.testing.assert_array_equal(net.c[plastic], p.alpha)
    np.testing.assert_allclose(net.w[plastic], np.clip(w0[plastic] + p.weight_dt * 0.5 * p.alpha, 0, p.w_max))
    np.testing.assert_array_equal(net.w[~plastic], w0[~plastic])
