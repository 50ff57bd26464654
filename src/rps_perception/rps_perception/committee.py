"""A committee of ELMs, each on its own group of feature columns, whose scores are averaged.

One ELM's random layer mixes all of its inputs.  Among the gesture features, 324 HOG values
and 67 shape measures (rings, extent profile, region measures), the shape measures carry a
sixth of every hidden unit's input.  Two ELMs, one on the shape measures and one on the HOG,
each see their own group whole.  The mean of their scores is more accurate than one ELM on
everything, at about the same cost per frame: 0.852-0.871 against 0.847 on rendered frames,
over seeds and sizes (docs/perception.md).  It is still an ELM: every member has a random hidden
layer and output weights from regularised least squares.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from rps_perception.elm import ExtremeLearningMachine, ModelFileError, read_model_file, write_model_file

COMMITTEE_FORMAT = "rps-elm-committee"
COMMITTEE_VERSION = 1


@dataclass(frozen=True)
class MemberSpec:
    """One member: the feature columns ``start:stop`` it reads, its hidden units, and the principal
    axes its inputs are projected onto (None: no projection)."""

    name: str
    start: int
    stop: int
    n_hidden: int
    n_components: int | None = None

    def __post_init__(self) -> None:
        if not 0 <= self.start < self.stop:
            raise ValueError(f"member {self.name!r}: columns {self.start}:{self.stop} are empty or negative")
        if self.n_hidden < 1 or (self.n_components is not None and self.n_components < 1):
            raise ValueError(f"member {self.name!r}: n_hidden and n_components must be >= 1")


class ELMCommittee:
    """ELMs on column groups of the same inputs; ``decision_function`` is the mean of theirs.

    Member ``i`` is seeded with ``random_state + i``.  The interface is that of
    :class:`~rps_perception.elm.ExtremeLearningMachine`.
    """

    def __init__(self, members: Sequence[MemberSpec], alpha: float = 1e-3, random_state: int = 0):
        if not members:
            raise ValueError("a committee needs at least one member")
        self.specs = tuple(members)
        self.alpha = float(alpha)
        self.random_state = int(random_state)
        self.members: list[ExtremeLearningMachine] = []
        self.meta: dict = {}

    def fit(self, x: np.ndarray, y: np.ndarray, classes: list[str] | None = None,
            sample_weight: np.ndarray | None = None) -> ELMCommittee:  # fmt: skip
        """Fit every member on its columns of ``x`` with the same labels and weights."""
        x = np.asarray(x, dtype=np.float32)
        if x.ndim != 2:
            raise ValueError(f"fit needs x of shape (n, d), got {x.shape}")
        widest = max(s.stop for s in self.specs)
        if x.shape[1] < widest:
            raise ValueError(f"fit: members read columns up to {widest}, x has {x.shape[1]}")
        self.members = [
            ExtremeLearningMachine(s.n_hidden, self.alpha, random_state=self.random_state + i,
                                   n_components=s.n_components).fit(x[:, s.start : s.stop], y, classes, sample_weight)
            for i, s in enumerate(self.specs)
        ]  # fmt: skip
        self._n_features = int(x.shape[1])
        return self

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
        """Mean of the members' scores (n, n_classes)."""
        self._check_fitted()
        x = np.atleast_2d(np.asarray(x, dtype=np.float32))
        if x.shape[1] != self._n_features:
            raise ValueError(f"expected {self._n_features} features, got {x.shape[1]}")
        return self.combine([self.member_scores(i, x) for i in range(len(self.members))])

    def member_scores(self, i: int, x: np.ndarray) -> np.ndarray:
        """Member ``i``'s scores (n, n_classes) for rows ``x`` of all the committee's columns."""
        spec = self.specs[i]
        return self.members[i].decision_function(x[:, spec.start : spec.stop])

    def combine(self, scores: Sequence[np.ndarray]) -> np.ndarray:
        """The committee's scores from every member's (in member order): their mean."""
        total = np.array(scores[0], dtype=np.float32)
        for s in scores[1:]:
            total += s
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
                  "members": [], "meta": self.meta}  # fmt: skip
        arrays = {}
        for i, (spec, member) in enumerate(zip(self.specs, self.members, strict=True)):
            m_header, m_arrays = member.state()
            header["members"].append({"spec": asdict(spec), "elm": m_header})
            arrays.update({f"m{i}.{k}": v for k, v in m_arrays.items()})
        return write_model_file(path, header, arrays)

    @classmethod
    def from_file_state(cls, header: dict, arrays: dict[str, np.ndarray], where: str) -> ELMCommittee:
        """The committee of a file's header and arrays; :class:`ModelFileError` if inconsistent."""
        if header.get("version") != COMMITTEE_VERSION:
            raise ModelFileError(f"{where}: committee v{header.get('version')}, expected v{COMMITTEE_VERSION}")
        try:
            specs = [MemberSpec(**m["spec"]) for m in header["members"]]
            model = cls(specs, header["alpha"], header["random_state"])
            n_features = int(header["n_features"])
            for i, m in enumerate(header["members"]):
                prefix = f"m{i}."
                own = {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)}
                model.members.append(ExtremeLearningMachine.from_state(m["elm"], own, f"{where} member {i}"))
        except ModelFileError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{where}: not a readable committee ({exc})") from None
        for spec, member in zip(specs, model.members, strict=True):
            if member.n_features_in_ != spec.stop - spec.start or spec.stop > n_features:
                raise ModelFileError(f"{where}: member {spec.name!r} does not fit columns {spec.start}:{spec.stop}")
        if any(member.classes_.tolist() != model.members[0].classes_.tolist() for member in model.members):
            raise ModelFileError(f"{where}: members disagree on the classes")
        model._n_features = n_features
        model.meta = header.get("meta", {})
        return model


GestureModel = ExtremeLearningMachine | ELMCommittee


def load_model(path: str | os.PathLike[str]) -> GestureModel:
    """Read a gesture model file: a committee, or a single ELM (older files)."""
    header, arrays = read_model_file(path)
    if header.get("format") == COMMITTEE_FORMAT:
        return ELMCommittee.from_file_state(header, arrays, str(path))
    return ExtremeLearningMachine.from_state(header, arrays, str(path))
