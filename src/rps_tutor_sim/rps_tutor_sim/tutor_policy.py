"""How the simulated tutor gives feedback: delay, missing and wrong feedback, intensity,
habituation.  Pure Python + numpy; the ROS tutor node and the offline harness share it."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np
from rps_common.records import record_from_mapping

TUTOR_RANGES: dict[str, tuple[float, float]] = {  # the one source of the tutor's ranges, inclusive
    "delay_min": (0.0, 60.0), "delay_max": (0.0, 60.0),  # s: a tutor who waits over a minute is gone
    "p_missing": (0.0, 1.0), "p_wrong": (0.0, 1.0),
    "intensity_spread": (0.0, 0.99),  # |r| in [1 - s, 1 + s]: s = 1 would allow a touch of 0
    "habituation_tau": (0.0, 1e7),  # s; 0: no habituation
}  # fmt: skip


@dataclass(frozen=True)
class TutorPolicy:
    """Feedback of the automated tutor.  Defaults: the paper's simulation (section III)."""

    delay_min: float = 0.0  # s, paper: delay uniform in [0, 5] s after the answer
    delay_max: float = 5.0
    p_missing: float = 0.0  # probability that no feedback is given (paper's simulation: reliable)
    p_wrong: float = 0.0  # probability that the feedback has the wrong sign
    intensity_spread: float = 0.0  # |r| uniform in [1 - s, 1 + s]; 0: r = +-1 as in the paper's
    #   simulation (a human's touch varies: the robot experiment)
    habituation_tau: float = 7200.0  # s, chosen: |r| decays as exp(-t / tau) over the run
    #   ("the amount of reward decreased slowly throughout the simulation"): 0.61 after 1 h.
    #   0 disables habituation.

    def to_dict(self) -> dict[str, Any]:
        """All values as a plain dict."""
        return asdict(self)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> TutorPolicy:
        """Build from a mapping, refusing unknown keys and bad values with a clear message."""
        return record_from_mapping(cls, values, "tutor")

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first value out of its range (TUTOR_RANGES, which the
        tutor node declares its parameters with too) or a delay range upside down."""
        for f in fields(self):
            lo, hi = TUTOR_RANGES[f.name]
            value = getattr(self, f.name)
            if not lo <= value <= hi:
                raise ValueError(f"tutor parameter {f.name}={value} must be in [{lo}, {hi}]")
        if self.delay_min > self.delay_max:
            raise ValueError(f"tutor delay range [{self.delay_min}, {self.delay_max}] must satisfy min <= max")

    def habituation(self, t: float) -> float:
        """Reward scale at time t of the run."""
        return math.exp(-t / self.habituation_tau) if self.habituation_tau > 0 else 1.0


@dataclass(frozen=True)
class Feedback:
    """The tutor's reaction to one answer."""

    given: bool  # False: the tutor forgot
    wrong: bool  # True: the sign is the opposite of what the answer deserved
    delay: float  # s after the answer
    reward: float  # signed r: > 0 left forearm (reward), < 0 right forearm (punishment)


def decide_feedback(policy: TutorPolicy, answer_correct: bool, t: float, rng: np.random.Generator) -> Feedback:
    """Draw the tutor's feedback to an answer given at time ``t``.

    The same number of draws is made whatever the outcome, so that changing one probability does
    not shift every later random number of the run.
    """
    u_missing, u_wrong, u_delay, u_intensity = rng.random(4)
    given = u_missing >= policy.p_missing
    wrong = u_wrong < policy.p_wrong
    delay = policy.delay_min + u_delay * (policy.delay_max - policy.delay_min)
    intensity = 1.0 + policy.intensity_spread * (2.0 * u_intensity - 1.0)
    sign = 1.0 if answer_correct != wrong else -1.0
    reward = sign * intensity * policy.habituation(t + delay) if given else 0.0
    return Feedback(given=bool(given), wrong=bool(wrong and given), delay=float(delay), reward=float(reward))
