"""Vocabulary (stimulus index, words) and the rules of Table I."""

import numpy as np
import pytest
from rps_common.vocabulary import Move, Outcome, stimulus_index, stimulus_moves, table_cell

from rps_common import rules


def test_stimulus_index_follows_table_one_order():
    assert [table_cell(stimulus_index(r, t)) for r in Move for t in Move] == list(range(11, 20))
    for k in range(9):
        assert stimulus_index(*stimulus_moves(k)) == k
    with pytest.raises(ValueError, match="out of range"):
        stimulus_moves(9)


def test_words_round_trip_and_unknown_words_are_named():
    for m in Move:
        assert Move.from_word(m.word) is m
    for o in Outcome:
        assert Outcome.from_word(o.word) is o
    with pytest.raises(ValueError, match="'lizard'.*rock, paper, scissors"):
        Move.from_word("lizard")
    with pytest.raises(ValueError, match="unknown answer word"):
        Outcome.from_word("draw")


def test_table_one_outcomes():
    table = {
        (Move.ROCK, Move.ROCK): Outcome.NO_ONE_WINS, (Move.ROCK, Move.PAPER): Outcome.YOU_WIN,
        (Move.ROCK, Move.SCISSORS): Outcome.I_WIN, (Move.PAPER, Move.ROCK): Outcome.I_WIN,
        (Move.PAPER, Move.PAPER): Outcome.NO_ONE_WINS, (Move.PAPER, Move.SCISSORS): Outcome.YOU_WIN,
        (Move.SCISSORS, Move.ROCK): Outcome.YOU_WIN, (Move.SCISSORS, Move.PAPER): Outcome.I_WIN,
        (Move.SCISSORS, Move.SCISSORS): Outcome.NO_ONE_WINS,
    }  # fmt: skip
    for (robot, tutor), expected in table.items():
        assert rules.outcome(robot, tutor) is expected
        assert rules.correct_action(stimulus_index(robot, tutor)) == int(expected)


def test_correct_mask_has_nine_correct_pathways_three_per_action():
    mask = rules.correct_mask()
    assert mask.shape == (9, 3)
    assert mask.sum() == 9
    np.testing.assert_array_equal(mask.sum(axis=1), 1)
    np.testing.assert_array_equal(mask.sum(axis=0), 3)
