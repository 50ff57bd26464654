"""A committee of ELMs, each on its own group of feature columns, whose scores are combined.

One ELM's random layer mixes all of its inputs.  Among the gesture features, 324 HOG values
and 67 shape measures (rings, extent profile, region measures), the shape measures carry a
sixth of every hidden unit's input.  Two ELMs, one on the shape measures and one on the HOG,
each see their own group whole.  The mean of their scores is more accurate than one ELM on
everything, at about the same cost per frame: 0.852-0.871 against 0.847 on rendered frames,
over seeds and sizes (docs/perception.md).  It is still an ELM: every member has a random hidden
layer and output weights from regularised least squares.

With ``joint_output`` the committee's scores are not the mean of the members' own: one output
layer over all the members' hidden units together is fitted by the same ridge least squares
(one ELM whose hidden units each read one feature group).  Each member keeps its own output
weights as well, from the diagonal block of the same Gram matrix, for the classifier's screen,
which reads the shape member alone.  On rendered frames this was worth a point over the mean
of the members (docs/perception.md), at the same cost per frame.

A member whose columns have a mirror map (``MemberSpec.mirror``: the HOG of a patch and of its
left-right mirror image) has a hidden layer blind to it (see ExtremeLearningMachine).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from rps_perception.elm import (
    ExtremeLearningMachine,
    ModelFileError,
    check_mirror,
    read_model_file,
    ridge_solve,
    weighted_gram,
    write_model_file,
)

COMMITTEE_FORMAT = "rps-elm-committee"
COMMITTEE_VERSION = 3  # 2 added the joint output layer, 3 the members' mirror; older files still load
PAIRED_ROWS = 4  # rows members_hidden takes through a shared layer in one product (4 rows, and
#   their mirror images, for each of two members: hidden_layer.SMALL_ROWS); a frame's kept
#   candidates are 1-3 rows in a look


@dataclass(frozen=True)
class MemberSpec:
    """One member: the feature columns ``start:stop`` it reads, its hidden units, the principal
    axes its inputs are projected onto (None: no projection), and the mirror map of its columns
    that its hidden layer is made invariant to (None: none; see ExtremeLearningMachine).
    ``layer_seed``: the member's random layer is drawn with the committee's ``random_state`` plus
    this (None: plus its index); two members of the same input and hidden sizes and the same
    layer seed have the same random layer, which a loaded committee keeps once in memory."""

    name: str
    start: int
    stop: int
    n_hidden: int
    n_components: int | None = None
    mirror: tuple[int, ...] | None = None
    layer_seed: int | None = None

    def __post_init__(self) -> None:
        if not 0 <= self.start < self.stop:
            raise ValueError(f"member {self.name!r}: columns {self.start}:{self.stop} are empty or negative")
        if self.n_hidden < 1 or (self.n_components is not None and self.n_components < 1):
            raise ValueError(f"member {self.name!r}: n_hidden and n_components must be >= 1")
        if self.mirror is not None:
            try:
                object.__setattr__(self, "mirror", check_mirror(self.mirror))  # a list from a file -> tuple
            except ValueError as exc:
                raise ValueError(f"member {self.name!r}: {exc}") from None
            if len(self.mirror) != self.stop - self.start:
                raise ValueError(f"member {self.name!r}: the mirror maps {len(self.mirror)} of its "
                                 f"{self.stop - self.start} columns")  # fmt: skip


class ELMCommittee:
    """ELMs on column groups of the same inputs; ``decision_function`` is the mean of theirs.

    Member ``i`` is seeded with ``random_state + i`` (or ``+ layer_seed``, :class:`MemberSpec`).
    The interface is that of
    :class:`~rps_perception.elm.ExtremeLearningMachine`.
    """

    def __init__(self, members: Sequence[MemberSpec], alpha: float = 1e-3, random_state: int = 0,
                 joint_output: bool = False):  # fmt: skip
        if not members:
            raise ValueError("a committee needs at least one member")
        self.specs = tuple(members)
        self.alpha = float(alpha)
        self.random_state = int(random_state)
        self.joint_output = bool(joint_output)
        self.members: list[ExtremeLearningMachine] = []
        self.joint_weights_: list[np.ndarray] | None = None  # per member: its rows of the joint output layer
        self.meta: dict = {}

    def fit(self, x: np.ndarray, y: np.ndarray, classes: list[str] | None = None,
            sample_weight: np.ndarray | None = None) -> ELMCommittee:  # fmt: skip
        """Fit every member on its columns of ``x`` with the same labels and weights (and, with
        ``joint_output``, the output layer over all their hidden units)."""
        x = np.asarray(x, dtype=np.float32)
        if x.ndim != 2:
            raise ValueError(f"fit needs x of shape (n, d), got {x.shape}")
        widest = max(s.stop for s in self.specs)
        if x.shape[1] < widest:
            raise ValueError(f"fit: members read columns up to {widest}, x has {x.shape[1]}")
        self.members = [
            ExtremeLearningMachine(s.n_hidden, self.alpha, random_state=self.random_state + _layer_seed(i, s),
                                   n_components=s.n_components, mirror=s.mirror)
            for i, s in enumerate(self.specs)
        ]  # fmt: skip
        self._n_features = int(x.shape[1])
        self.joint_weights_ = None
        if not self.joint_output:
            for member, spec in zip(self.members, self.specs, strict=True):
                member.fit(x[:, spec.start : spec.stop], y, classes, sample_weight)
            return self
        targets = sw = None
        for member, spec in zip(self.members, self.specs, strict=True):
            _, targets, sw = member.init_layer(x[:, spec.start : spec.stop], y, classes, sample_weight)
        _share_random_layers(self.members)  # before the Gram matrix: its hidden layers read one copy
        units = np.cumsum([0] + [s.n_hidden for s in self.specs])
        gram, rhs = weighted_gram(self._all_hidden, x, targets, sw, int(units[-1]))
        for i, member in enumerate(self.members):  # each member's own layer: its block of the Gram matrix
            a, b = units[i], units[i + 1]
            member.output_weights_ = ridge_solve(gram[a:b, a:b], rhs[a:b], self.alpha)
        joint = ridge_solve(gram, rhs, self.alpha)
        self.joint_weights_ = [joint[units[i] : units[i + 1]] for i in range(len(self.members))]
        return self

    def _all_hidden(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate([self.member_hidden(i, x) for i in range(len(self.members))], axis=1)

    @property
    def classes_(self) -> np.ndarray:
        """Class labels, in the order of the score columns."""
        self._check_fitted()
        return self.members[0].classes_

    @property
    def n_features_in_(self) -> int:
        """Number of input features the committee takes."""
        self._check_fitted()
        return self._n_features

    def decision_function(self, x: np.ndarray) -> np.ndarray:
        """The committee's scores (n, n_classes): see :meth:`scores_from_hidden`."""
        self._check_fitted()
        x = np.atleast_2d(np.asarray(x, dtype=np.float32))
        if x.shape[1] != self._n_features:
            raise ValueError(f"expected {self._n_features} features, got {x.shape[1]}")
        return self.scores_from_hidden([self.member_hidden(i, x) for i in range(len(self.members))])

    def member_hidden(self, i: int, x: np.ndarray) -> np.ndarray:
        """Member ``i``'s hidden activations (n, its units) for rows ``x`` of the committee's columns
        (or of the first columns up to the member's last)."""
        spec = self.specs[i]
        return self.members[i].hidden(x[:, spec.start : spec.stop])

    def members_hidden(self, indices: Sequence[int], x: np.ndarray) -> list[np.ndarray]:
        """The hidden activations of members ``indices`` for rows ``x`` (n, the committee's
        columns).  For a frame's few rows (at most PAIRED_ROWS), members that share a random layer
        (``layer_seed``) and read their inputs projected with a mirror are taken through it
        together: both members' inputs and mirror images as one product of 4n rows, a multiple of
        the 4 rows OpenBLAS multiplies at a time (hidden_layer.py), with the weights read once."""
        out: dict[int, np.ndarray] = {}
        n = len(x)
        if 0 < n <= PAIRED_ROWS:
            for a, b in zip(indices, indices[1:], strict=False):  # neighbours in ``indices``
                ma, mb = self.members[a], self.members[b]
                if (a in out or not ma.pairs_mirror or not mb.pairs_mirror
                        or ma.input_weights_ is not mb.input_weights_ or ma.biases_ is not mb.biases_
                        or ma.activation != mb.activation):  # fmt: skip
                    continue
                sa, sb = self.specs[a], self.specs[b]
                pairs = np.concatenate([ma.paired_inputs(x[:, sa.start : sa.stop]),
                                        mb.paired_inputs(x[:, sb.start : sb.stop])])  # fmt: skip
                h = ma.activate(pairs)  # rows: a's n rows and mirror images interleaved, then b's
                out[a] = (h[0 : 2 * n : 2] + h[1 : 2 * n : 2]) * np.float32(0.5)
                out[b] = (h[2 * n :: 2] + h[2 * n + 1 :: 2]) * np.float32(0.5)
        return [out[i] if i in out else self.member_hidden(i, x) for i in indices]

    def member_scores(self, i: int, x: np.ndarray) -> np.ndarray:
        """Member ``i``'s own scores (n, n_classes) for rows ``x`` of all the committee's columns."""
        return self.member_output(i, self.member_hidden(i, x))

    def member_output(self, i: int, hidden: np.ndarray) -> np.ndarray:
        """Member ``i``'s own scores from its hidden activations."""
        return hidden @ self.members[i].output_weights_

    def scores_from_hidden(self, hidden: Sequence[np.ndarray]) -> np.ndarray:
        """The committee's scores from every member's hidden activations (in member order): the
        joint output layer's, or without one the mean of the members' own scores."""
        if self.joint_weights_ is not None:
            total = hidden[0] @ self.joint_weights_[0]
            for h, w in zip(hidden[1:], self.joint_weights_[1:], strict=True):
                total += h @ w
            return total
        total = self.member_output(0, hidden[0])
        for i, h in enumerate(hidden[1:], start=1):
            total += self.member_output(i, h)
        return total / len(self.members)

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Class labels (n,)."""
        return self.classes_[np.argmax(self.decision_function(x), axis=1)]

    def _check_fitted(self) -> None:
        if not self.members:
            raise RuntimeError("ELMCommittee is not fitted; call fit() or load_model()")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the committee to one ``.npz`` file atomically."""
        self._check_fitted()
        header = {"format": COMMITTEE_FORMAT, "version": COMMITTEE_VERSION, "alpha": self.alpha,
                  "random_state": self.random_state, "n_features": self._n_features,
                  "joint_output": self.joint_weights_ is not None, "members": [], "meta": self.meta}  # fmt: skip
        arrays = {}
        for i, w in enumerate(self.joint_weights_ or []):
            arrays[f"joint{i}"] = w
        for i, (spec, member) in enumerate(zip(self.specs, self.members, strict=True)):
            m_header, m_arrays = member.state()
            header["members"].append({"spec": asdict(spec), "elm": m_header})
            arrays.update({f"m{i}.{k}": v for k, v in m_arrays.items()})
        return write_model_file(path, header, arrays)

    @classmethod
    def from_file_state(cls, header: dict, arrays: dict[str, np.ndarray], where: str) -> ELMCommittee:
        """The committee of a file's header and arrays; :class:`ModelFileError` if inconsistent."""
        if header.get("version") not in (1, 2, COMMITTEE_VERSION):
            raise ModelFileError(f"{where}: committee v{header.get('version')}, expected v{COMMITTEE_VERSION}")
        try:
            specs = [MemberSpec(**m["spec"]) for m in header["members"]]
            joint = bool(header.get("joint_output", False))
            model = cls(specs, header["alpha"], header["random_state"], joint)
            n_features = int(header["n_features"])
            for i, m in enumerate(header["members"]):
                prefix = f"m{i}."
                own = {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)}
                model.members.append(ExtremeLearningMachine.from_state(m["elm"], own, f"{where} member {i}"))
            if joint:
                model.joint_weights_ = [arrays[f"joint{i}"].astype(np.float32) for i in range(len(specs))]
        except ModelFileError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{where}: not a readable committee ({exc})") from None
        for spec, member in zip(specs, model.members, strict=True):
            if member.n_features_in_ != spec.stop - spec.start or spec.stop > n_features:
                raise ModelFileError(f"{where}: member {spec.name!r} does not fit columns {spec.start}:{spec.stop}")
            if member.mirror != spec.mirror:
                raise ModelFileError(f"{where}: member {spec.name!r} and its ELM disagree on the mirror")
        if any(member.classes_.tolist() != model.members[0].classes_.tolist() for member in model.members):
            raise ModelFileError(f"{where}: members disagree on the classes")
        for member, w in zip(model.members, model.joint_weights_ or [], strict=False):
            if w.shape != member.output_weights_.shape or not np.all(np.isfinite(w)):
                raise ModelFileError(f"{where}: the joint output layer does not fit the members")
        model._n_features = n_features
        model.meta = header.get("meta", {})
        _share_random_layers(model.members)
        return model


def _layer_seed(i: int, spec: MemberSpec) -> int:
    return i if spec.layer_seed is None else spec.layer_seed


def _share_random_layers(members: Sequence[ExtremeLearningMachine]) -> None:
    """Members whose random layers are equal (drawn with the same seed) are given one array of
    them: one copy of the weights to read, which keeps more of the model in the cache."""
    for j, later in enumerate(members):
        for earlier in members[:j]:
            if (earlier.input_weights_.shape == later.input_weights_.shape
                    and np.array_equal(earlier.input_weights_, later.input_weights_)
                    and np.array_equal(earlier.biases_, later.biases_)):  # fmt: skip
                later.input_weights_, later.biases_ = earlier.input_weights_, earlier.biases_
                break


GestureModel = ExtremeLearningMachine | ELMCommittee


def load_model(path: str | os.PathLike[str]) -> GestureModel:
    """Read a gesture model file: a committee, or a single ELM (older files)."""
    header, arrays = read_model_file(path)
    if header.get("format") == COMMITTEE_FORMAT:
        return ELMCommittee.from_file_state(header, arrays, str(path))
    return ExtremeLearningMachine.from_state(header, arrays, str(path))
