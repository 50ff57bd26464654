"""The rules of rock-paper-scissors, as the paper's Table I: the only place they live.

Only the tutor and evaluation code import this module; the learner never does.
"""

from __future__ import annotations

import numpy as np

from rps_common.vocabulary import N_ACTIONS, N_STIMULI, Move, Outcome, stimulus_moves

_BEATS = {Move.ROCK: Move.SCISSORS, Move.PAPER: Move.ROCK, Move.SCISSORS: Move.PAPER}


def outcome(robot: Move, tutor: Move) -> Outcome:
    """Who wins, from the iCub's point of view (Table I)."""
    if robot == tutor:
        return Outcome.NO_ONE_WINS
    return Outcome.I_WIN if _BEATS[robot] == tutor else Outcome.YOU_WIN


def correct_action(stimulus: int) -> int:
    """The right action index for a stimulus index (Table I order)."""
    return int(outcome(*stimulus_moves(stimulus)))


def correct_mask() -> np.ndarray:
    """9x3 boolean array: True where pathway (stimulus, action) is a correct association."""
    mask = np.zeros((N_STIMULI, N_ACTIONS), dtype=bool)
    for k in range(N_STIMULI):
        mask[k, correct_action(k)] = True
    return mask
