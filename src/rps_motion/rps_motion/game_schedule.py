"""The game driver's schedule (no ROS): when trials start, which move the robot plays, which cue
is due, what to say to an answer and which face to show to a touch.

The node (``game_driver_node``) turns what this returns into messages; everything that decides
is here, with the node's random generator, so a seeded schedule is the same in both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rps_common.vocabulary import N_MOVES, Move, Outcome

from rps_motion.choreography import FACE_HAPPY, FACE_NEUTRAL, FACE_SAD, Cue, next_interval, trial_cues

FACE_REWARD_THRESHOLD = 0.05  # summed |reward| of a trial at which the touch is taken as given


@dataclass(frozen=True)
class TrialStart:
    """A trial begins: the robot will play ``move``; its face goes back to neutral."""

    trial: int
    move: Move
    face: str = FACE_NEUTRAL


class GameSchedule:
    """Trials every ``interval_min``-``interval_max`` s, each a random move and its cues."""

    def __init__(self, rng: np.random.Generator, interval_min: float, interval_max: float) -> None:
        if interval_min > interval_max:
            raise ValueError(f"interval_min {interval_min} > interval_max {interval_max}")
        self.rng = rng
        self.interval_min, self.interval_max = float(interval_min), float(interval_max)
        self.trial = -1
        self.move: Move | None = None
        self.cues: list[Cue] = []
        self.trial_start: float | None = None
        self.next_trial_at: float | None = None
        self.answered = self.face_shown = False
        self.reward_sum = 0.0

    def _interval(self) -> float:
        return next_interval(self.rng, self.interval_min, self.interval_max)

    def tick(self, t: float) -> tuple[TrialStart | None, list[Cue]]:
        """Time ``t``: the trial that starts now (if one does) and the cues due, in order."""
        if self.next_trial_at is None or t < (self.trial_start or 0.0) - 1.0:  # first tick, or time went back
            self.next_trial_at = t + self._interval()
        start = None
        if t >= self.next_trial_at:
            self.trial += 1
            self.trial_start = t
            self.next_trial_at = t + self._interval()
            self.move = Move(int(self.rng.integers(N_MOVES)))
            self.cues = trial_cues(self.move)
            self.answered = self.face_shown = False
            self.reward_sum = 0.0
            start = TrialStart(self.trial, self.move)
        due = []
        while self.cues and t >= self.trial_start + self.cues[0].t:
            due.append(self.cues.pop(0))
        return start, due

    def answer(self, outcome: Outcome) -> str:
        """The sentence to say for the learner's answer; ``ValueError`` when no trial waits for one."""
        if self.trial < 0 or self.answered:
            raise ValueError(f"dropped answer {outcome.word!r}: no trial is waiting for one")
        self.answered = True
        return outcome.sentence

    def reward(self, r: float) -> str | None:
        """The face to show once this trial's touch is clear (once a trial), else None."""
        self.reward_sum += r
        if not self.face_shown and abs(self.reward_sum) >= FACE_REWARD_THRESHOLD:
            self.face_shown = True
            return FACE_HAPPY if self.reward_sum > 0 else FACE_SAD
        return None
