"""The 800-neuron random rate network with RCHP plasticity (paper section II.B-C), or with one
of the other network rules of the bench (``LearnerParams.rule``: hebbian, eh; rps_learner.rchp).

The network knows stimulus indices 0..n_inputs-1 and action indices 0..n_outputs-1 and nothing
of what they mean.  All randomness (connectivity, groups, noise) comes from one seeded
``numpy.random.Generator`` whose state is part of the saved state, so a run resumed from a save
continues bit for bit as the uninterrupted run would.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from rps_common.files import atomic_write_bytes

from rps_learner import rchp
from rps_learner.params import LearnerParams

NETWORK_RULE_CODE = {"rchp": rchp.RULE_RCHP, "hebbian": rchp.RULE_HEBBIAN, "eh": rchp.RULE_EH}
STATE_FORMAT = "rps_learner.state/3"  # /3: the rule and the eh rule's means (v_bar, mbar)


class StateFileError(ValueError):
    """A learner state file that is damaged, foreign or of another network."""


@dataclass
class StepRecord:
    """What :meth:`RCHPNetwork.advance` records per step (arrays of length n_steps)."""

    output_activity: np.ndarray  # (n, n_outputs) mean v of each output group at t + dt
    modulation: np.ndarray  # (n,) m(t)
    thresholds: np.ndarray  # (n, 2) theta_hi, theta_lo after the step
    counts: np.ndarray  # (n, 2) rare correlations, rare decorrelations in the step

    @classmethod
    def concatenate(cls, records: list[StepRecord], n_outputs: int) -> StepRecord:
        """One record of consecutive ``records`` (empty arrays for none)."""
        if len(records) == 1:
            return records[0]
        if not records:
            return cls(np.empty((0, n_outputs)), np.empty(0), np.empty((0, 2)), np.empty((0, 2), dtype=np.int64))
        return cls(*(np.concatenate([getattr(r, f.name) for r in records]) for f in fields(cls)))


class RCHPNetwork:
    """Random recurrent rate network trained by modulated RCHP.

    Parameters
    ----------
    params : LearnerParams
        Model values (see :mod:`rps_learner.params`).
    seed : int
        Seed of the generator for connectivity, groups and noise.
    """

    def __init__(self, params: LearnerParams | None = None, seed: int = 0) -> None:
        self.params = params or LearnerParams()
        self.params.validate()
        if self.params.rule not in NETWORK_RULE_CODE:
            raise ValueError(f"learner rule {self.params.rule!r} is not a rule of the network "
                             f"(rps_learner.learners.make_learner builds every rule)")  # fmt: skip
        self.seed = int(seed)
        self.rng = np.random.Generator(np.random.PCG64(self.seed))
        self.saved_extra: dict[str, Any] = {}  # the ``extra`` of the file this state was loaded from
        self._build()

    # ---------------------------------------------------------------- construction
    def _build(self) -> None:
        p = self.params
        n, ne = p.n_neurons, p.n_excitatory
        rng = self.rng
        self.excitatory = np.arange(n) < ne
        self.kappa = np.where(self.excitatory, p.kappa_exc, p.kappa_inh).astype(np.float64)
        conn = rng.random((n, n)) < p.p_connect  # conn[j, i]: synapse j -> i
        np.fill_diagonal(conn, False)  # no self-connections
        post, pre = np.nonzero(conn.T)  # sorted by post, then pre
        exc_post = self.excitatory[post]
        exc_pre = self.excitatory[pre]
        plastic = exc_post & (exc_pre | p.plastic_from_inhibitory)
        # the kernel's layout (rps_learner.rchp): the plastic synapses first, then the fixed ones,
        # each by post then pre; the order is a stable sort, so it depends on the connectivity only
        order = np.argsort(~plastic, kind="stable")
        post, pre, exc_post, exc_pre = post[order], pre[order], exc_post[order], exc_pre[order]
        self.plastic = plastic[order]
        self.n_plastic = int(self.plastic.sum())
        self.pre = pre.astype(np.int32)
        self.post = post.astype(np.int32)
        self.plastic_ptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(post[: self.n_plastic], minlength=n), out=self.plastic_ptr[1:])
        self.fixed_ptr = np.full(n + 1, self.n_plastic, dtype=np.int64)
        np.cumsum(np.bincount(post[self.n_plastic :], minlength=n), out=self.fixed_ptr[1:])
        self.fixed_ptr[1:] += self.n_plastic
        # the same arrays as the kernel indexes them, unsigned (rps_learner.rchp.U1)
        self._kernel_index = (self.plastic_ptr.view(np.uint64), self.fixed_ptr.view(np.uint64),
                              self.pre.view(np.uint32))  # fmt: skip
        w = np.empty(len(pre))
        if p.w_exc_init_spread > 0:
            lo = max(0.0, p.w_exc_init - p.w_exc_init_spread)
            hi = min(p.w_max, p.w_exc_init + p.w_exc_init_spread)
            w_plastic = rng.uniform(lo, hi, size=self.n_plastic)
        else:
            w_plastic = np.full(self.n_plastic, p.w_exc_init)
        w[self.plastic] = w_plastic
        fixed = ~self.plastic
        w[fixed] = np.where(exc_pre[fixed], p.w_to_inh, np.where(exc_post[fixed], p.w_inh, p.w_inh_to_inh))
        w[self.plastic & ~exc_pre] = p.w_inh  # plastic I -> E synapses start at the fixed value
        self.w = w
        self.c = np.zeros(len(pre))
        # groups
        pool = np.flatnonzero(self.excitatory) if p.groups_excitatory else np.arange(n)
        n_groups = p.n_inputs + p.n_outputs
        if p.groups_disjoint:
            chosen = rng.permutation(pool)[: n_groups * p.group_size]
            groups = chosen.reshape(n_groups, p.group_size)
        else:
            groups = np.stack([rng.choice(pool, p.group_size, replace=False) for _ in range(n_groups)])
        self.input_groups = np.sort(groups[: p.n_inputs], axis=1).astype(np.int64)
        self.output_groups = np.sort(groups[p.n_inputs :], axis=1).astype(np.int64)
        # pathway id of every synapse: k * n_outputs + a for input group k -> output group a
        in_member = np.full((p.n_inputs, n), False)
        out_member = np.full((p.n_outputs, n), False)
        for g, members in enumerate(self.input_groups):
            in_member[g, members] = True
        for g, members in enumerate(self.output_groups):
            out_member[g, members] = True
        pid = np.full(len(pre), -1, dtype=np.int64)
        for g in range(p.n_inputs):
            for a in range(p.n_outputs):
                sel = in_member[g, pre] & out_member[a, post]
                pid[sel] = g * p.n_outputs + a
        self._pathway_synapses = np.flatnonzero(pid >= 0)  # the synapses of any pathway, in order
        self._pathway_id = pid[self._pathway_synapses]
        self._pathway_count = np.bincount(self._pathway_id, minlength=p.n_inputs * p.n_outputs)
        # dynamic state
        self.v = np.zeros(n)
        self.v_prev = np.zeros(n)
        self.S = np.zeros(n)
        self.active_input: int | None = None
        self.active_action: int | None = None
        self.fstate = np.array([0.0, p.theta_hi0, p.theta_lo0, 0.0])  # m, theta_hi, theta_lo, mbar
        self.v_bar = np.zeros(n)  # eh: v low-passed
        self.istate = np.zeros(4, dtype=np.int64)
        fifo_len = int(round(p.rate_window / p.dt))
        self.fifo_corr = np.zeros(fifo_len, dtype=np.int64)
        self.fifo_decorr = np.zeros(fifo_len, dtype=np.int64)
        self.adapt_thresholds = p.rule == "rchp"  # the other rules have no events to keep rare
        self._constants = self._make_constants()

    def _make_constants(self) -> np.ndarray:
        p = self.params
        k = np.zeros(rchp.N_CONSTANTS)
        count_scale = p.rate_window * self.n_plastic / 100.0  # %/s -> events in the FIFO
        k[rchp.K_GAMMA] = p.gamma
        k[rchp.K_ALPHA] = p.alpha
        k[rchp.K_BETA] = p.beta
        k[rchp.K_C_DECAY] = math.exp(-p.dt / p.tau_c)
        k[rchp.K_M_DECAY] = math.exp(-p.dt / p.tau_m)
        k[rchp.K_LAM] = p.lambda_
        k[rchp.K_B_DT] = p.b * p.dt
        k[rchp.K_WRATE] = p.weight_dt
        k[rchp.K_WMAX] = p.w_max
        k[rchp.K_CCLIP] = p.trace_clip
        k[rchp.K_MCLIP] = p.m_clip
        k[rchp.K_ETA_DT] = p.eta * p.dt
        k[rchp.K_HIGH_COUNT] = p.rate_high * count_scale
        k[rchp.K_LOW_COUNT] = p.rate_low * count_scale
        k[rchp.K_THLO_MAX] = p.theta_lo_max
        k[rchp.K_THHI_MIN] = p.theta_hi_min
        k[rchp.K_ADAPT] = 1.0 if self.adapt_thresholds else 0.0
        k[rchp.K_RULE] = NETWORK_RULE_CODE[p.rule]
        k[rchp.K_HEBB_RATE] = p.hebbian_rate if p.rule == "hebbian" else p.eh_rate
        k[rchp.K_VBAR_DECAY] = math.exp(-p.dt / p.eh_tau_v)
        k[rchp.K_MBAR_DECAY] = math.exp(-p.dt / p.eh_tau_r)
        return k

    # ---------------------------------------------------------------- inputs
    def set_thresholds(self, theta_hi: float, theta_lo: float, adapt: bool = True) -> None:
        """Set the RCHP thresholds; ``adapt=False`` holds them fixed (no rarity control)."""
        self.fstate[rchp.S_THETA_HI] = theta_hi
        self.fstate[rchp.S_THETA_LO] = theta_lo
        self.adapt_thresholds = adapt
        self._constants = self._make_constants()

    def set_input(self, stimulus: int | None) -> None:
        """Activate input group ``stimulus`` (S = input_strength) or none."""
        if stimulus is not None and not 0 <= stimulus < self.params.n_inputs:
            raise ValueError(f"stimulus {stimulus} out of range 0..{self.params.n_inputs - 1}")
        self.active_input = stimulus
        self._update_drive()

    def set_action_feedback(self, action: int | None) -> None:
        """Feed the performing output group back (u += action_feedback) or stop."""
        if action is not None and not 0 <= action < self.params.n_outputs:
            raise ValueError(f"action {action} out of range 0..{self.params.n_outputs - 1}")
        self.active_action = action
        self._update_drive()

    def _update_drive(self) -> None:
        self.S[:] = 0.0
        if self.active_input is not None:
            self.S[self.input_groups[self.active_input]] += self.params.input_strength
        if self.active_action is not None:
            self.S[self.output_groups[self.active_action]] += self.params.action_feedback

    # ---------------------------------------------------------------- dynamics
    def advance(self, n_steps: int, reward: np.ndarray | None = None) -> StepRecord:
        """Advance ``n_steps`` steps; ``reward[t]`` is r at step t (impulse, default 0)."""
        n_steps = int(n_steps)
        p = self.params
        noise = self.rng.uniform(-p.noise, p.noise, size=(n_steps, p.n_neurons))
        if reward is None:
            reward = np.zeros(n_steps)
        else:
            reward = np.ascontiguousarray(reward, dtype=np.float64)
            if reward.shape != (n_steps,):
                raise ValueError(f"reward must have shape ({n_steps},), got {reward.shape}")
            if not np.all(np.isfinite(reward)):
                raise ValueError("reward contains NaN or Inf")
        return self._run_kernel(n_steps, noise, reward)

    def _run_kernel(self, n_steps: int, noise: np.ndarray, reward: np.ndarray) -> StepRecord:
        rec = StepRecord(
            output_activity=np.empty((n_steps, self.params.n_outputs)),
            modulation=np.empty(n_steps),
            thresholds=np.empty((n_steps, 2)),
            counts=np.empty((n_steps, 2), dtype=np.int64),
        )
        rchp.advance(
            n_steps, *self._kernel_index, self.kappa, self.w, self.c,
            self.v_prev, self.v, self.v_bar, self.S, noise, reward, self._constants, self.fstate,
            self.istate, self.fifo_corr, self.fifo_decorr, self.output_groups,
            rec.output_activity, rec.modulation, rec.thresholds, rec.counts,
        )  # fmt: skip
        return rec

    def compile_kernels(self) -> None:
        """Compile the step kernel (or load it from numba's cache) now, for this network's arrays,
        by running it for 0 steps: nothing changes, no random number is drawn.  A node calls this
        before it subscribes, so that the compile (seconds on a cold cache) is over before the
        session's clock starts, not taken from its first trial."""
        self._run_kernel(0, np.empty((0, self.params.n_neurons)), np.zeros(0))

    # ---------------------------------------------------------------- read-outs
    @property
    def step_count(self) -> int:
        """Steps advanced since construction."""
        return int(self.istate[rchp.I_STEP])

    @property
    def time(self) -> float:
        """Simulated time in seconds."""
        return self.step_count * self.params.dt

    @property
    def modulation(self) -> float:
        """m(t)."""
        return float(self.fstate[rchp.S_M])

    @property
    def thresholds(self) -> tuple[float, float]:
        """(theta_hi, theta_lo)."""
        return float(self.fstate[rchp.S_THETA_HI]), float(self.fstate[rchp.S_THETA_LO])

    def rates(self) -> tuple[float, float]:
        """Rare correlation and decorrelation rates over the FIFO, in % of plastic synapses/s."""
        steps = min(self.step_count, len(self.fifo_corr))
        if steps == 0:
            return 0.0, 0.0
        scale = 100.0 / (self.n_plastic * steps * self.params.dt)
        return float(self.istate[rchp.I_CORR_SUM] * scale), float(self.istate[rchp.I_DECORR_SUM] * scale)

    def output_activity(self) -> np.ndarray:
        """Mean current activity v of each output group."""
        return self.v[self.output_groups].mean(axis=1)

    def pathways(self) -> np.ndarray:
        """(n_inputs, n_outputs): mean weight of the synapses from input group k to output group a."""
        p = self.params
        sums = np.bincount(self._pathway_id, weights=self.w[self._pathway_synapses],
                           minlength=p.n_inputs * p.n_outputs)  # fmt: skip
        with np.errstate(invalid="ignore", divide="ignore"):
            means = sums / self._pathway_count
        return means.reshape(p.n_inputs, p.n_outputs)

    def mean_plastic_weight(self) -> float:
        """Mean of all plastic weights."""
        return float(self.w[self.plastic].mean())

    # ---------------------------------------------------------------- persistence
    _ARRAYS = ("w", "c", "v", "v_prev", "v_bar", "fstate", "istate", "fifo_corr", "fifo_decorr")

    def state_digest(self) -> str:
        """A short SHA-256 of the whole state (arrays and RNG): equal digests, equal states bit for bit."""
        return state_digest(self, self._ARRAYS)

    def save(self, path: str | os.PathLike[str], extra: dict[str, Any] | None = None) -> Path:
        """Write the whole state to one ``.npz`` file atomically (temp file, fsync, rename).

        ``extra`` (JSON-able) is stored alongside, for the owner's own bookkeeping; :meth:`load`
        gives it back as ``saved_extra``."""
        return write_state(path, self, self._ARRAYS, format=STATE_FORMAT, extra=extra,
                           adapt_thresholds=self.adapt_thresholds)  # fmt: skip

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> RCHPNetwork:
        """Rebuild a network from :meth:`save`; raises :class:`StateFileError` if unusable."""
        return cls.from_state(Path(path), *read_state(path))

    @classmethod
    def from_state(cls, path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> RCHPNetwork:
        """Rebuild from what :meth:`save` wrote (``read_state`` of ``path``)."""
        net = rebuild(cls, path, meta, arrays, STATE_FORMAT, finite=("w", "c"), finite_what="weights or traces")
        net.adapt_thresholds = bool(meta["adapt_thresholds"])
        net._constants = net._make_constants()
        net._update_drive()
        return net


def read_state(path: str | os.PathLike[str]) -> tuple[dict, dict[str, np.ndarray]]:
    """The metadata and arrays of a learner state file (of any rule); StateFileError if unusable."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise StateFileError(f"{path}: not a learner state file ({exc})") from None
    if "meta" not in arrays:
        raise StateFileError(f"{path}: no 'meta' entry, not a learner state file")
    try:
        meta = json.loads(arrays["meta"].tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise StateFileError(f"{path}: damaged metadata ({exc})") from None
    if not isinstance(meta, dict):
        raise StateFileError(f"{path}: damaged metadata (not a mapping)")
    return meta, arrays


def restore_arrays(learner: Any, names: tuple[str, ...], arrays: dict[str, np.ndarray], path: Path) -> None:
    """Copy the saved ``arrays`` into the learner's own, refusing a missing one or one of another
    shape or type (a file of another network)."""
    for name in names:
        if name not in arrays:
            raise StateFileError(f"{path}: missing array {name!r}")
        current, value = getattr(learner, name), arrays[name]
        if value.shape != current.shape or value.dtype != current.dtype:
            raise StateFileError(f"{path}: array {name!r} has shape {value.shape} {value.dtype}, "
                                 f"expected {current.shape} {current.dtype}")  # fmt: skip
        current[...] = value


def rebuild(cls: Any, path: Path, meta: dict, arrays: dict[str, np.ndarray], state_format: str,
            finite: tuple[str, ...], finite_what: str) -> Any:  # fmt: skip
    """A learner of class ``cls`` (with ``_ARRAYS``) from what ``write_state`` wrote: its format
    checked, its arrays restored and those named ``finite`` free of NaN/Inf, its generator, active
    input and action and ``extra`` (as ``saved_extra``) back; StateFileError if unusable."""
    if meta.get("format") != state_format:
        raise StateFileError(f"{path}: format {meta.get('format')!r}, expected {state_format!r}")
    learner = cls(LearnerParams.from_mapping(meta["params"]), seed=meta["seed"])
    restore_arrays(learner, cls._ARRAYS, arrays, path)
    if not all(np.all(np.isfinite(getattr(learner, name))) for name in finite):
        raise StateFileError(f"{path}: {finite_what} contain NaN/Inf")
    learner.rng.bit_generator.state = meta["rng"]
    learner.active_input, learner.active_action = meta["active_input"], meta["active_action"]
    learner.saved_extra = dict(meta.get("extra") or {})
    return learner


def state_digest(learner: Any, names: tuple[str, ...]) -> str:
    """A short SHA-256 of a learner's arrays ``names`` and its generator's state."""
    h = hashlib.sha256()
    for name in names:
        h.update(np.ascontiguousarray(getattr(learner, name)).tobytes())
    h.update(json.dumps(learner.rng.bit_generator.state, sort_keys=True).encode())
    return h.hexdigest()[:16]


def write_state(path: str | os.PathLike[str], learner: Any, names: tuple[str, ...], **meta: Any) -> Path:
    """Write a learner's arrays ``names`` and its metadata (``meta``, with the seed, the
    parameters, the generator and the active input and action) to one ``.npz`` atomically."""
    meta = {**meta, "extra": meta.get("extra") or {}, "seed": learner.seed, "params": learner.params.to_dict(),
            "rng": learner.rng.bit_generator.state, "active_input": learner.active_input,
            "active_action": learner.active_action}  # fmt: skip
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
             **{name: getattr(learner, name) for name in names})  # fmt: skip
    return atomic_write_bytes(Path(path), buf.getvalue())
