"""``td``: a tabular learner over the 9 stimuli x 3 answers, in place of the network.

A baseline a user might pick instead of a neural model (docs/learning_rules.md).  It meets the
loop as the network does (:class:`rps_learner.learner_loop.LearnerLoop` drives both): at a
stimulus's onset it picks its answer from its values ``Q[s, a]`` (softmax with inverse
temperature ``td_beta``, or epsilon-greedy) and shows it as its output activity (1 for the chosen
answer, 0 for the others) until the next stimulus; the answer's action feedback marks the pair
eligible (``e[s, a] = 1``), and eligibility decays as exp(-t / td_tau_e).  It reads the reward
signal as the network does: a step's summed touches r.  At a step with r != 0, every pair moves
towards r in proportion to its eligibility, ``Q += td_rate e (r - Q)``: TD(lambda) with one-step
episodes (the game has no next state), the credit of a late reward shared by the answers still
eligible.  A missing touch changes nothing.

Like the network, it never knows which answer is right, and every random draw comes from one
seeded generator whose state is saved with it.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from rps_learner.network import StepRecord, rebuild, state_digest, write_state
from rps_learner.params import LearnerParams

STATE_FORMAT = "rps_learner.td_state/1"


class TabularTD:
    """The ``td`` rule: values over stimulus x answer, eligibility traces in time."""

    def __init__(self, params: LearnerParams | None = None, seed: int = 0) -> None:
        self.params = params or LearnerParams(rule="td")
        self.params.validate()
        self.seed = int(seed)
        self.rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([self.seed, 0x7464])))
        p = self.params
        self.Q = np.zeros((p.n_inputs, p.n_outputs))
        self.e = np.zeros((p.n_inputs, p.n_outputs))
        self.istate = np.zeros(1, dtype=np.int64)  # steps advanced
        self.choice = np.full(1, -1, dtype=np.int64)  # the answer shown, -1 before the first stimulus
        self.last_r = np.zeros(1)
        self.active_input: int | None = None
        self.active_action: int | None = None
        self.saved_extra: dict[str, Any] = {}
        self.n_plastic = 0  # no synapses: no rare events, rates 0
        self.adapt_thresholds = False

    # ---------------------------------------------------------------- inputs
    def set_input(self, stimulus: int | None) -> None:
        """A stimulus's onset: pick the answer (shown until the next one); None: input off."""
        p = self.params
        if stimulus is not None and not 0 <= stimulus < p.n_inputs:
            raise ValueError(f"stimulus {stimulus} out of range 0..{p.n_inputs - 1}")
        if stimulus is not None:
            self.choice[0] = self._pick(self.Q[stimulus])
        self.active_input = stimulus

    def _pick(self, q: np.ndarray) -> int:
        p = self.params
        if p.td_policy == "epsilon":
            if self.rng.random() < p.td_epsilon:
                return int(self.rng.integers(len(q)))
            best = np.flatnonzero(q == q.max())
            return int(best[self.rng.integers(len(best))])  # ties broken at random, not by order
        z = p.td_beta * (q - q.max())
        prob = np.exp(z) / np.exp(z).sum()
        return int(self.rng.choice(len(q), p=prob))

    def set_action_feedback(self, action: int | None) -> None:
        """The answer is performed: the (stimulus, answer) pair becomes eligible."""
        if action is not None and not 0 <= action < self.params.n_outputs:
            raise ValueError(f"action {action} out of range 0..{self.params.n_outputs - 1}")
        if action is not None and self.active_input is not None:
            self.e[self.active_input, action] = 1.0  # replacing trace
        self.active_action = action

    # ---------------------------------------------------------------- dynamics
    def advance(self, n_steps: int, reward: np.ndarray | None = None) -> StepRecord:
        """Advance ``n_steps`` steps; ``reward[t]`` is r at step t."""
        n_steps = int(n_steps)
        p = self.params
        reward = np.zeros(n_steps) if reward is None else np.asarray(reward, dtype=np.float64)
        if reward.shape != (n_steps,):
            raise ValueError(f"reward must have shape ({n_steps},), got {reward.shape}")
        if not np.all(np.isfinite(reward)):
            raise ValueError("reward contains NaN or Inf")
        decay = math.exp(-p.dt / p.td_tau_e)
        done = 0
        for t in np.flatnonzero(reward):  # the eligibility of the steps in between only decays
            self.e *= decay ** (t + 1 - done)
            done = t + 1
            self.Q += p.td_rate * self.e * (reward[t] - self.Q)
        self.e *= decay ** (n_steps - done)
        self.istate[0] += n_steps
        if n_steps:
            self.last_r[0] = reward[-1]
        out = np.zeros((n_steps, p.n_outputs))
        if self.choice[0] >= 0:
            out[:, self.choice[0]] = 1.0
        return StepRecord(output_activity=out, modulation=reward.copy(), thresholds=np.zeros((n_steps, 2)),
                          counts=np.zeros((n_steps, 2), dtype=np.int64))  # fmt: skip

    def compile_kernels(self) -> None:
        """Nothing to compile."""

    # ---------------------------------------------------------------- read-outs
    @property
    def step_count(self) -> int:
        """Steps advanced since construction."""
        return int(self.istate[0])

    @property
    def time(self) -> float:
        """Simulated time in seconds."""
        return self.step_count * self.params.dt

    @property
    def modulation(self) -> float:
        """The reward of the last step (td has no modulation of its own)."""
        return float(self.last_r[0])

    @property
    def thresholds(self) -> tuple[float, float]:
        """No thresholds: (0, 0)."""
        return 0.0, 0.0

    def rates(self) -> tuple[float, float]:
        """No rare events: (0, 0)."""
        return 0.0, 0.0

    def output_activity(self) -> np.ndarray:
        """1 for the answer shown, 0 for the others."""
        out = np.zeros(self.params.n_outputs)
        if self.choice[0] >= 0:
            out[self.choice[0]] = 1.0
        return out

    def pathways(self) -> np.ndarray:
        """(n_inputs, n_outputs): the values Q, td's counterpart of the network's pathways."""
        return self.Q.copy()

    # ---------------------------------------------------------------- persistence
    _ARRAYS = ("Q", "e", "istate", "choice", "last_r")

    def state_digest(self) -> str:
        """A short SHA-256 of the whole state (arrays and RNG)."""
        return state_digest(self, self._ARRAYS)

    def save(self, path: str | os.PathLike[str], extra: dict[str, Any] | None = None) -> Path:
        """Write the whole state to one ``.npz`` atomically, as the network does."""
        return write_state(path, self, self._ARRAYS, format=STATE_FORMAT, extra=extra)

    @classmethod
    def from_state(cls, path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> TabularTD:
        """Rebuild from what :meth:`save` wrote (``rps_learner.network.read_state`` of ``path``)."""
        return rebuild(cls, path, meta, arrays, STATE_FORMAT, finite=("Q", "e"), finite_what="values or traces")

