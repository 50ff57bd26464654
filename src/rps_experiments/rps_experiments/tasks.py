"""The tasks of the learning-rules bench (docs/learning_rules.md): what the tutor judges by, and
when it gives feedback.  The world's side only: the learner sees stimulus indices and never
imports this module.

- ``rps``: the paper's Table I.
- ``reversal``: from the middle of the run on, the tutor judges by the reversed rules: every win
  becomes a loss and the reverse, draws stay.
- ``extinction``: after EXTINCTION_AFTER_S the tutor gives no more feedback.
- ``rpsls``: rock-paper-scissors-lizard-Spock, 25 stimuli and the same 3 answers, on a network
  grown to hold 25 + 3 groups (offline only: the game driver, renderer and recogniser know 3 moves).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from rps_common.vocabulary import Outcome, pair_index
from rps_learner.params import LearnerParams

from rps_common import rules

EXTINCTION_AFTER_S = 1800.0  # s of feedback before the tutor stops (the 30 minutes)
RPSLS_MOVES = ("rock", "paper", "scissors", "lizard", "spock")
RPSLS_BEATS = {"rock": ("scissors", "lizard"), "paper": ("rock", "spock"), "scissors": ("paper", "lizard"),
               "lizard": ("spock", "paper"), "spock": ("scissors", "rock")}  # fmt: skip
REVERSED = {Outcome.I_WIN: Outcome.YOU_WIN, Outcome.YOU_WIN: Outcome.I_WIN, Outcome.NO_ONE_WINS: Outcome.NO_ONE_WINS}


@dataclass(frozen=True)
class Task:
    """One task: its moves, the right answer to a stimulus at a time, and when feedback comes."""

    name: str
    moves: tuple[str, ...] = ("rock", "paper", "scissors")

    @property
    def n_moves(self) -> int:
        """Moves each player draws from."""
        return len(self.moves)

    @property
    def n_stimuli(self) -> int:
        """(robot move, tutor move) pairs: the learner's input groups."""
        return self.n_moves**2

    def stimulus(self, robot: int, tutor: int) -> int:
        """The stimulus index of a pair, robot-major as Table I."""
        return pair_index(robot, tutor, self.n_moves)

    def correct_action(self, stimulus: int, t: float, duration: float) -> int:
        """The answer the tutor rewards for ``stimulus`` at time ``t`` of a run of ``duration`` s."""
        if self.name == "rpsls":
            robot, tutor = self.moves[stimulus // self.n_moves], self.moves[stimulus % self.n_moves]
            if robot == tutor:
                return int(Outcome.NO_ONE_WINS)
            return int(Outcome.I_WIN if tutor in RPSLS_BEATS[robot] else Outcome.YOU_WIN)
        right = Outcome(rules.correct_action(stimulus))
        if self.name == "reversal" and t >= duration / 2:
            right = REVERSED[right]
        return int(right)

    def correct_mask(self, t: float, duration: float) -> np.ndarray:
        """(n_stimuli, 3) bool: the pathways of the answers rewarded at time ``t``."""
        mask = np.zeros((self.n_stimuli, len(Outcome)), dtype=bool)
        for k in range(self.n_stimuli):
            mask[k, self.correct_action(k, t, duration)] = True
        return mask

    def feedback_on(self, t: float) -> bool:
        """Whether the tutor gives feedback for an answer at time ``t``."""
        return not (self.name == "extinction" and t >= EXTINCTION_AFTER_S)

    def learner_params(self, learner: LearnerParams) -> LearnerParams:
        """The learner for this task: rpsls grows the network so that 25 + 3 disjoint groups fit,
        keeping the paper's proportions (620 of 800 excitatory, 600 of them in groups) and its
        p_connect; the other tasks leave it as it is."""
        if self.name != "rpsls":
            return learner
        groups = (self.n_stimuli + learner.n_outputs) * learner.group_size  # 1400 excitatory cells
        scale = groups / ((9 + 3) * 50)
        n_exc = round(620 * scale)
        return replace(learner, n_inputs=self.n_stimuli, n_excitatory=n_exc, n_neurons=round(800 * scale))


TASKS = {name: Task(name, RPSLS_MOVES if name == "rpsls" else ("rock", "paper", "scissors"))
         for name in ("rps", "reversal", "extinction", "rpsls")}  # fmt: skip
