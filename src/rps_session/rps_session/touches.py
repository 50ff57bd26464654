"""Touch episodes: the tutor's feedback as a person gives it (evaluation code, not the learner's).

The skin reader turns every pressed 50 Hz skin sample into a signed reward on ``/rps/reward``
(left forearm > 0, right < 0).  A *touch* is a contiguous run of pressed samples on one forearm:
two runs more than ``TOUCH_GAP_S`` apart are two touches, and so are two samples that press
different taxels (:func:`skin_touches`, when the bag has the skin arrays; a finger that moves
on keeps most of its taxels, a new press lands elsewhere).  A touch belongs to the latest
answer before its onset: a late touch is still feedback on the trial it
was meant for, however many seconds after the answer it comes.  The learner never sees any of
this; it gets each sample's reward as it comes (paper section II.C).
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from rps_common.topics import SKIN_CONTACT_THRESHOLD, SKIN_RATE_HZ

TOUCH_GAP_S = 1.5  # s without a pressed sample that ends a touch.  Chosen: the skin sends a sample
#   every 0.02 s while touched, and its messages carry no stamp, so they are timed on arrival; on
#   sim time at 10x the simulated tutor publishes them in bursts, and a press of 1 s arrived as
#   two runs 0.7 s apart, and its end was stamped after the next answer (so an answer does not end a
#   touch).  Two touches of one forearm less than this apart are taken as one
SAMPLE_PERIOD_S = 1.0 / SKIN_RATE_HZ  # s of contact one reward sample stands for
MIN_PATCH_OVERLAP = 0.5  # two samples of one forearm whose pressed taxels overlap less than this
#   (intersection over union) are two touches.  Chosen: consecutive samples of one fingertip share
#   nearly all their taxels; the simulated tutor presses a random 24-taxel patch each time, and
#   two patches overlap this much only 5 % of the time.  The split matters on sim time under
#   load, where a press arrives spread out and can run into the next trial's without a gap


@dataclass(frozen=True)
class Touch:
    """One touch: where, when, how long and how much."""

    side: str  # "left" (reward) or "right" (punishment)
    onset: float  # s, time of its first sample
    end: float  # s, time of its last sample plus one sample period
    total: float  # signed sum of its samples' rewards (what the learner was given in all)
    samples: int

    @property
    def length(self) -> float:
        """s from the onset to the end."""
        return self.end - self.onset


@dataclass
class _Run:
    """A touch under way: what :class:`TouchSegmenter` and :func:`skin_touches` both keep."""

    side: str
    onset: float
    last: float  # s, its latest sample
    total: float = 0.0
    samples: int = 0
    taxels: frozenset[int] = frozenset()  # pressed at its latest sample (skin arrays only)

    def add(self, t: float, reward: float, taxels: frozenset[int] = frozenset()) -> None:
        self.last, self.taxels = max(self.last, t), taxels
        self.total += reward
        self.samples += 1

    def touch(self) -> Touch:
        return Touch(self.side, self.onset, self.last + SAMPLE_PERIOD_S, self.total, self.samples)


class TouchSegmenter:
    """Splits a stream of reward samples into touches, one forearm at a time."""

    def __init__(self, gap_s: float = TOUCH_GAP_S) -> None:
        self.gap_s = float(gap_s)
        self._open: dict[str, _Run] = {}

    def add(self, t: float, reward: float) -> list[Touch]:
        """Take the sample ``reward`` at ``t``; returns the touches that it shows to be over."""
        done = self.close(t)
        if reward == 0.0:
            return done
        side = "left" if reward > 0 else "right"
        self._open.setdefault(side, _Run(side, t, t)).add(t, reward)
        return done

    def close(self, t: float | None = None) -> list[Touch]:
        """The touches over by ``t`` (no sample for ``gap_s``), or every open one when ``t`` is None."""
        over = [side for side, run in self._open.items() if t is None or t - run.last > self.gap_s]
        return sorted((self._open.pop(side).touch() for side in over), key=lambda touch: touch.onset)


def touch_episodes(rewards: Iterable[tuple[float, float]], gap_s: float = TOUCH_GAP_S) -> list[Touch]:
    """Every touch in a session's ``(t, reward)`` samples (in time order), by onset."""
    seg = TouchSegmenter(gap_s)
    touches: list[Touch] = []
    for t, r in rewards:
        touches += seg.add(float(t), float(r))
    touches += seg.close()
    return sorted(touches, key=lambda touch: touch.onset)


def latest_before(times: Sequence[float], t: float) -> int | None:
    """Index of the latest of the sorted ``times`` at or before ``t``; None if there is none."""
    i = bisect.bisect_right(times, t)
    return i - 1 if i else None


def skin_touches(
    skin: Mapping[str, Sequence[tuple[float, np.ndarray]]],
    rewards: Sequence[tuple[float, float]],
    gap_s: float = TOUCH_GAP_S,
    contact_threshold: float = SKIN_CONTACT_THRESHOLD,
) -> list[Touch]:
    """Every touch in a session's skin arrays (``skin["left"]``, ``skin["right"]``: (t, 384
    values)), by onset.  A touch's total is the sum of the rewards the skin reader gave for its
    samples: it gives one per pressed sample, in order, so the k-th pressed sample of a forearm
    is paired with the k-th reward of that forearm's sign."""
    touches: list[Touch] = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        side_rewards = [r for _, r in rewards if r * sign > 0]
        k = 0
        run: _Run | None = None
        for t, values in skin.get(side, ()):
            pressed = frozenset(np.flatnonzero(np.asarray(values) > contact_threshold).tolist())
            if not pressed:
                continue
            r = side_rewards[k] if k < len(side_rewards) else 0.0
            k += 1
            if run is not None:
                overlap = len(pressed & run.taxels) / len(pressed | run.taxels)
                if t - run.last > gap_s or overlap < MIN_PATCH_OVERLAP:
                    touches.append(run.touch())
                    run = None
            run = run or _Run(side, t, t)
            run.add(t, r, pressed)
        if run is not None:
            touches.append(run.touch())
    return sorted(touches, key=lambda touch: touch.onset)
