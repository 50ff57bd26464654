"""Every look of a frame made once, then the classifier's choice replayed over them (no rclpy).

:meth:`GestureClassifier.classify` makes the later looks only as it needs them, so measuring what
one look adds means classifying every frame again without it.  Here each frame's every look is
made once, with its forced answer and the time it took (:func:`record`); :func:`replay` then runs
the classifier's own :meth:`~GestureClassifier.choose` over those answers, with some looks left
out, and sums the time of the looks it asked for.  The replay of all looks gives what
``classify`` gives (tested); leaving a look out gives what a classifier without it would, as long
as no other look depends on it (the retry boxes skip a look whose regions equal an earlier one's,
so leaving out a box can let a later box's equal regions through: the replay then counts them as
left out too).  ``bench/look_replay.py`` prints the table.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, replace

import numpy as np
from rps_perception.classifier import NONE, GestureClassifier, GestureResult
from rps_perception.paired import paired_p_value


@dataclass(frozen=True)
class LookRecord:
    """One look of a frame: its name, forced answer and the seconds it took (regions and reading)."""

    name: str
    forced: GestureResult
    seconds: float


@dataclass(frozen=True)
class FrameRecord:
    """Every look of one frame, in the order the classifier makes them, and the frame's true class."""

    truth: str
    looks: tuple[LookRecord, ...]


def record(clf: GestureClassifier, rgb: np.ndarray, truth: str = "") -> FrameRecord:
    """Make every look of ``rgb`` and read each (forced), timing each."""
    out = []
    looks = clf.looks(rgb)
    while True:
        start = time.perf_counter()
        frame = next(looks, None)
        if frame is None:
            break
        answer = clf.read_look(frame, forced=True)
        out.append(LookRecord(frame.name, answer, time.perf_counter() - start))
    return FrameRecord(truth, tuple(out))


def unforced(clf: GestureClassifier, answer: GestureResult) -> GestureResult:
    """A forced answer as the unforced read of the same look gives it: none unless its margin is
    above ``min_margin``."""
    return answer if answer.margin > clf.min_margin else replace(answer, label=NONE, box=None)


def replay(clf: GestureClassifier, frame: FrameRecord,
           without: Iterable[str] = ()) -> tuple[GestureResult, float, int]:  # fmt: skip
    """(answer, seconds, looks made) of ``clf.choose`` over the recorded looks, those named in
    ``without`` left out (never the first)."""
    skip = set(without)
    looks = [frame.looks[0], *(k for k in frame.looks[1:] if k.name not in skip)]
    used = [0]

    def later() -> Iterator[GestureResult]:
        for look in looks[1:]:
            used[0] += 1
            yield unforced(clf, look.forced)

    answer = clf.choose(unforced(clf, looks[0].forced), later())
    made = looks[: 1 + used[0]]
    return answer, sum(k.seconds for k in made), len(made)


@dataclass(frozen=True)
class PolicyResult:
    """A policy's accuracy and mean time over recorded frames; the frames it alone reads right
    (``gains``, against all looks) and those it alone misreads (``losses``)."""

    without: tuple[str, ...]
    accuracy: float
    ms_per_frame: float
    looks_per_frame: float
    gains: int
    losses: int

    @property
    def p_value(self) -> float:
        """McNemar's exact test of the policy against all looks: the two-sided chance of a split
        of the frames only one of them reads right at least this uneven, were neither better
        (1.0 when they agree on every frame).  On 2000 frames, 10 gained against 2 lost is 0.04;
        7 against 3, 0.34."""
        return paired_p_value(self.gains, self.losses)


def compare(clf: GestureClassifier, frames: Sequence[FrameRecord],
            policies: Iterable[tuple[str, ...]]) -> list[PolicyResult]:  # fmt: skip
    """Each policy (the looks it leaves out; () first, as the reference) replayed over ``frames``."""
    out = []
    base: list[bool] = []
    for without in [(), *(p for p in policies if p)]:
        runs = [replay(clf, f, without) for f in frames]
        right = [a.label == f.truth for (a, _, _), f in zip(runs, frames, strict=True)]
        base = base or right  # the first policy, all looks, is the reference
        out.append(PolicyResult(
            tuple(without), float(np.mean(right)), 1e3 * float(np.mean([s for _, s, _ in runs])),
            float(np.mean([n for _, _, n in runs])),
            sum(r and not b for r, b in zip(right, base, strict=True)),
            sum(b and not r for r, b in zip(right, base, strict=True)),
        ))  # fmt: skip
    return out


@dataclass(frozen=True)
class ClassCost:
    """One true class's frames under a policy: how many, the share read right, and the mean time
    and looks they took."""

    truth: str
    frames: int
    accuracy: float
    ms_per_frame: float
    looks_per_frame: float


def by_class(clf: GestureClassifier, frames: Sequence[FrameRecord],
             without: Iterable[str] = ()) -> list[ClassCost]:  # fmt: skip
    """A policy (the looks it leaves out) replayed over ``frames``, class by true class, in the order
    the classes first appear: where the time goes (a frame without a hand is given every look)."""
    skip = tuple(without)
    runs: dict[str, list[tuple[bool, float, int]]] = {}
    for f in frames:
        answer, seconds, made = replay(clf, f, skip)
        runs.setdefault(f.truth, []).append((answer.label == f.truth, seconds, made))
    return [ClassCost(truth, len(rows), float(np.mean([r for r, _, _ in rows])),
                      1e3 * float(np.mean([s for _, s, _ in rows])), float(np.mean([n for _, _, n in rows])))
            for truth, rows in runs.items()]  # fmt: skip


LATER_LOOKS = ("segments", "dark", "dark segments", "balance")  # in the classifier's order, after
#   the retry boxes' looks ("retry 1", "retry 2", ..)


def _look_order(name: str) -> tuple[int, int]:
    if name.startswith("retry "):
        return 0, int(name.split()[1])
    return 1, LATER_LOOKS.index(name) if name in LATER_LOOKS else len(LATER_LOOKS)


def look_names(frames: Iterable[FrameRecord]) -> list[str]:
    """The later looks' names over ``frames``, in the classifier's order."""
    return sorted({k.name for f in frames for k in f.looks[1:]}, key=_look_order)
