"""Moves, outcomes and the stimulus index of the paper's Table I.

The learner only ever sees a stimulus index 0..8 and answers an action index 0..2; this module
says what those numbers are called.  Which outcome is *right* for a stimulus is the tutor's
business (``rps_common.rules``, beside this module, which the learner never imports).
"""

from __future__ import annotations

from enum import IntEnum


class Move(IntEnum):
    """A hand configuration, in the row/column order of Table I."""

    ROCK = 0
    PAPER = 1
    SCISSORS = 2

    @property
    def word(self) -> str:
        """The word used on ``/rps/robot_move`` and ``/rps/tutor_move``."""
        return self.name.lower()

    @classmethod
    def from_word(cls, word: str) -> Move:
        """Parse a move word; raises ``ValueError`` naming the allowed words."""
        try:
            return cls[word.strip().upper()]
        except KeyError:
            allowed = ", ".join(m.word for m in cls)
            raise ValueError(f"unknown move word {word!r} (allowed: {allowed})") from None


class Outcome(IntEnum):
    """An answer of the robot: the action index of the learner's output groups."""

    I_WIN = 0
    YOU_WIN = 1
    NO_ONE_WINS = 2

    @property
    def word(self) -> str:
        """The word used on ``/rps/answer`` (``i_win``, ``you_win``, ``no_one_wins``)."""
        return self.name.lower()

    @property
    def sentence(self) -> str:
        """What the robot says on ``/iSpeak``."""
        return {"I_WIN": "I win", "YOU_WIN": "you win", "NO_ONE_WINS": "no one wins"}[self.name]

    @classmethod
    def from_word(cls, word: str) -> Outcome:
        """Parse an answer word; raises ``ValueError`` naming the allowed words."""
        try:
            return cls[word.strip().upper()]
        except KeyError:
            allowed = ", ".join(o.word for o in cls)
            raise ValueError(f"unknown answer word {word!r} (allowed: {allowed})") from None

    @classmethod
    def from_sentence(cls, text: str) -> Outcome | None:
        """The answer a spoken sentence gives (case and punctuation ignored), None if it is none."""
        key = " ".join(text.lower().replace(",", " ").replace(".", " ").replace("!", " ").split())
        for o in cls:
            if o.sentence.lower() == key:
                return o
        return None


N_MOVES = len(Move)
N_STIMULI = N_MOVES * N_MOVES
N_ACTIONS = len(Outcome)


def pair_index(robot: int, tutor: int, n_moves: int) -> int:
    """The stimulus of a (robot move, tutor move) pair of ``n_moves`` moves each, robot-major as
    Table I."""
    return int(robot) * n_moves + int(tutor)


def stimulus_index(robot: Move, tutor: Move) -> int:
    """Stimulus 0..8 for (iCub move, tutor move), Table I order: 0 is cell 11, 8 is cell 19."""
    return pair_index(robot, tutor, N_MOVES)


def stimulus_moves(index: int) -> tuple[Move, Move]:
    """Inverse of :func:`stimulus_index`: (iCub move, tutor move)."""
    if not 0 <= index < N_STIMULI:
        raise ValueError(f"stimulus index {index} out of range 0..{N_STIMULI - 1}")
    return Move(index // N_MOVES), Move(index % N_MOVES)


def table_cell(index: int) -> int:
    """The paper's Table I cell label (11..19) of a stimulus index."""
    return 11 + stimulus_moves(index)[0] * N_MOVES + stimulus_moves(index)[1]
