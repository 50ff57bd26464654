"""The compiled kernel steps as the dense reference in the paper's notation does (rps_learner.reference)."""

import copy

import numpy as np
import pytest
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams
from rps_learner.reference import DenseReference


@pytest.mark.parametrize("rule", ["rchp", "hebbian", "eh"])
def test_the_kernel_steps_as_the_dense_reference_does(rule):
    """Two stimuli, an answer fed back, rewards and a punishment over 26 s (past the 10 s window of
    the thresholds' FIFO): every step's events, and the state after each stretch, agree, for each
    rule of the network."""
    net = RCHPNetwork(LearnerParams(rule=rule), seed=3)
    ref = DenseReference.of(net)
    p = net.params
    plan = [(0, None, 0.0), (0, 1, 1.0), (None, None, 0.0), (4, None, 0.0), (4, 2, -1.0), (None, None, 0.5)] * 3
    events = 0
    for stimulus, action, r in plan:
        net.set_action_feedback(action)
        net.set_input(stimulus)
        n_steps = 7
        reward = np.zeros(n_steps)
        reward[2] = r
        noise = copy.deepcopy(net.rng).uniform(-p.noise, p.noise, size=(n_steps, p.n_neurons))
        S = net.S.copy()
        rec = net.advance(n_steps, reward)
        for t in range(n_steps):
            assert ref.step(S, reward[t], noise[t]) == tuple(rec.counts[t]), f"step {t} of {stimulus, action, r}"
        events += int(rec.counts.sum())
        np.testing.assert_allclose(net.v, ref.v, atol=1e-9)
        np.testing.assert_allclose(net.w, ref.W[net.pre, net.post], atol=1e-9)
        np.testing.assert_allclose(net.c, ref.C[net.pre, net.post], atol=1e-9)
        assert abs(net.modulation - ref.m) < 1e-12
        np.testing.assert_allclose(net.thresholds, (ref.theta_hi, ref.theta_lo), atol=1e-12)
        np.testing.assert_allclose(net.v_bar, ref.v_bar, atol=1e-12)
    if rule == "rchp":  # the test exercised Eqs. 1-3 and the FIFO
        assert events > 100 and net.thresholds != (p.theta_hi0, p.theta_lo0)
    else:  # no events, fixed thresholds, and the weights moved
        assert events == 0 and net.thresholds == (p.theta_hi0, p.theta_lo0)
        assert np.abs(net.w[net.plastic] - RCHPNetwork(LearnerParams(rule=rule), seed=3).w[net.plastic]).max() > 1e-3
