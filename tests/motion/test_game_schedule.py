"""The game driver's schedule without ROS: trial times, moves, cues, answers, faces."""

import numpy as np
import pytest
from rps_common.vocabulary import Move, Outcome
from rps_motion.choreography import FACE_HAPPY, FACE_NEUTRAL, FACE_SAD
from rps_motion.game_schedule import FACE_REWARD_THRESHOLD, GameSchedule


def run(schedule, until, step=0.02):
    """(t, start, cues) of every tick with something in it, ticking every ``step`` s."""
    out = []
    for t in np.arange(0.0, until, step):
        start, cues = schedule.tick(float(t))
        if start or cues:
            out.append((float(t), start, cues))
    return out


def seeded(seed=0):
    return GameSchedule(np.random.default_rng(seed), 6.0, 12.0)


def test_trials_come_every_6_to_12_s_each_counting_to_go_and_showing_the_move_at_go():
    events = run(seeded(), 120.0)
    starts = [(t, s) for t, s, _ in events if s]
    gaps = np.diff([t for t, _ in starts])
    assert len(starts) >= 9 and gaps.min() >= 6.0 - 0.03 and gaps.max() <= 12.0 + 0.03
    assert [s.trial for _, s in starts] == list(range(len(starts))) and starts[0][1].face == FACE_NEUTRAL
    words = [c.word for _, _, cues in events for c in cues if c.word]
    assert words[:4] == ["one", "two", "three", "go"]
    shows = [c for _, _, cues in events for c in cues if c.show_move]
    assert len(shows) >= len(starts) - 1 and all(c.word == "go" for c in shows)
    assert {s.move for _, s in starts} <= set(Move)


def test_the_same_seed_gives_the_same_schedule_and_another_seed_another():
    def moves(seed):
        return [(round(t, 2), s.move) for t, s, _ in run(seeded(seed), 200.0) if s]

    assert moves(4) == moves(4) and moves(4) != moves(5)


def test_an_answer_is_said_once_per_trial_and_refused_when_none_is_waiting():
    sched = seeded()
    with pytest.raises(ValueError, match="no trial is waiting"):
        sched.answer(Outcome.I_WIN)
    run(sched, 13.0)
    assert sched.answer(Outcome.YOU_WIN) == "you win"
    with pytest.raises(ValueError, match="no trial is waiting"):
        sched.answer(Outcome.I_WIN)


def test_a_touch_shows_one_face_per_trial_of_its_sign():
    sched = seeded()
    run(sched, 13.0)
    assert sched.reward(FACE_REWARD_THRESHOLD / 2) is None
    assert sched.reward(FACE_REWARD_THRESHOLD) == FACE_HAPPY
    assert sched.reward(1.0) is None  # one face a trial
    t = 13.0
    while sched.tick(t)[0] is None:  # the next trial resets it
        t += 0.02
    assert sched.reward(-1.0) == FACE_SAD


def test_time_going_back_reschedules_the_next_trial_from_the_new_time():
    sched = seeded()
    run(sched, 30.0)
    start, _ = sched.tick(1.0)  # a replay or a restarted clock
    assert start is None and 1.0 + 6.0 <= sched.next_trial_at <= 1.0 + 12.0


def test_an_interval_range_upside_down_is_refused():
    with pytest.raises(ValueError, match="interval_min"):
        GameSchedule(np.random.default_rng(0), 12.0, 6.0)
