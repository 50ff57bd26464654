"""The learner's side of a trial, step by step: the core of the learner node (no ROS).

Events arrive as they happen (the robot's move at "go", the tutor's move once the camera has
seen it, touches as reward), and the network advances one step of dt per :meth:`step`.  The
two moves of a trial form the stimulus (Table I order); the input group stays on for
``input_duration``; the answer is the output group with the highest mean activity over the
``readout_window`` from one step after onset; the answering group
then gets the action feedback for ``feedback_duration``.  Rewards are summed between steps and
enter the modulation as one impulse at the next step.

The loop knows moves and actions only as indices; it never knows which answer is right.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
from rps_common.protocol import PAIR_WINDOW, TrialProtocol
from rps_common.vocabulary import pair_index

from rps_learner.learners import Learner
from rps_learner.network import StepRecord

MAX_ABS_REWARD = 10.0  # |r| summed over one step beyond this is clipped (a stuck sensor, a burst)


@dataclass
class Answer:
    """The learner's answer to a trial."""

    trial: int
    stimulus: int
    action: int
    activity: np.ndarray  # mean output-group activity over the readout window


class LearnerLoop:
    """Drives a learner (rps_learner.learners: the network, or td) from trial events, one step
    at a time."""

    def __init__(self, net: Learner, protocol: TrialProtocol | None = None) -> None:
        self.net = net
        self.n_moves = math.isqrt(net.params.n_inputs)  # a stimulus is a pair of moves: 3 x 3 in the
        #   game, 5 x 5 in the bench's rpsls
        if self.n_moves**2 != net.params.n_inputs:
            raise ValueError(f"n_inputs={net.params.n_inputs} is not the square of a number of moves")
        protocol = protocol or TrialProtocol()
        dt = net.params.dt
        self.dt = dt
        self.input_steps = max(1, round(protocol.input_duration / dt))
        self.readout_steps = max(1, round(protocol.readout_window / dt))
        self.feedback_steps = max(1, round(protocol.feedback_duration / dt))
        self.counts: Counter[str] = Counter()
        self.trial = -1
        self._robot: tuple[int, float] | None = None  # (move, time) of the current trial
        self._tutor: tuple[int, float] | None = None  # a tutor move waiting for its robot move
        self._paired = False
        self._onset: int | None = None  # step of stimulus onset
        self._window: list[np.ndarray] = []
        self._input_off_at: int | None = None
        self._feedback_off_at: int | None = None
        self._pending_reward = 0.0

    @property
    def pending_reward(self) -> float:
        """Reward waiting for the next step."""
        return self._pending_reward

    @property
    def waiting_tutor_move(self) -> bool:
        """A tutor move was seen and waits for the robot's move of its trial."""
        return self._tutor is not None

    @property
    def answer_due(self) -> int | None:
        """The step count at which the answer to the current stimulus is made (None: no stimulus)."""
        return self._decide_at

    @property
    def time(self) -> float:
        """Simulated time of the network (s)."""
        return self.net.time

    # ------------------------------------------------------------------ events
    def on_robot_move(self, move: int) -> None:
        """The robot showed ``move`` (index 0..2): a new trial starts."""
        if not 0 <= move < self.n_moves:
            raise ValueError(f"robot move {move} out of range 0..{self.n_moves - 1}")
        self.trial += 1
        self._robot = (move, self.time)
        self._paired = False
        if self._tutor is not None and abs(self.time - self._tutor[1]) <= PAIR_WINDOW:
            self._start_stimulus(self._tutor[0])
        elif self._tutor is not None:
            self.counts["stale_tutor_move"] += 1  # seen too long before this trial to belong to it
        self._tutor = None

    def on_tutor_move(self, move: int) -> bool:
        """The tutor's ``move`` was seen; returns False if it belongs to no trial (dropped)."""
        if not 0 <= move < self.n_moves:
            raise ValueError(f"tutor move {move} out of range 0..{self.n_moves - 1}")
        if self._robot is not None and not self._paired and self.time - self._robot[1] <= PAIR_WINDOW:
            self._start_stimulus(move)
            return True
        if self._robot is not None and self._paired and self.time - self._robot[1] <= PAIR_WINDOW:
            self.counts["duplicate_tutor_move"] += 1
            return False
        if self._tutor is not None:
            self.counts["stale_tutor_move"] += 1  # replaced by a newer sighting before any robot move
        self._tutor = (move, self.time)  # may be early: wait for the robot's move
        return True

    def on_reward(self, r: float) -> None:
        """Add a touch's reward (signed) to the next step's impulse."""
        if not math.isfinite(r):
            raise ValueError(f"reward {r!r} is not a finite number")
        self._pending_reward += float(r)

    def _start_stimulus(self, tutor_move: int) -> None:
        robot = self._robot[0]
        stim = pair_index(robot, tutor_move, self.n_moves)
        self._paired = True
        self._stimulus = int(stim)
        self.net.set_input(self._stimulus)
        self._onset = self.net.step_count
        self._window = []
        self._input_off_at = self._onset + self.input_steps
        self.counts["stimuli"] += 1

    # ------------------------------------------------------------------ time
    def step(self) -> Answer | None:
        """Advance the network one step; returns the answer when one is made at this step."""
        answers, _ = self.run(1)
        return answers[0] if answers else None

    def run(self, n_steps: int) -> tuple[list[Answer], StepRecord]:
        """Advance ``n_steps`` steps with no new event in between; returns the answers made and
        every step's record.

        The network advances in as few kernel calls as the protocol allows: a call ends where
        the loop must act (the end of a readout window, input or feedback off), so the result
        is the same as ``n_steps`` calls of :meth:`step`, the same random draws included.
        """
        answers: list[Answer] = []
        records: list[StepRecord] = []
        end = self.net.step_count + int(n_steps)
        while self.net.step_count < end:
            start = self.net.step_count
            stop = min(t for t in (end, self._decide_at, self._input_off_at, self._feedback_off_at)
                       if t is not None and t > start)  # fmt: skip
            rec = self.net.advance(stop - start, self._take_reward(stop - start))
            records.append(rec)
            if self._onset is not None:
                lo, hi = max(start, self._onset + 1), min(stop, self._decide_at)
                if hi > lo:  # the readout window is output_activity[onset + 1 : decide_at]
                    self._window.append(rec.output_activity[lo - start : hi - start])
            if stop == self._decide_at:
                answers.append(self._decide(stop))
            if stop == self._input_off_at:
                self.net.set_input(None)
                self._input_off_at = None
            if stop == self._feedback_off_at:
                self.net.set_action_feedback(None)
                self._feedback_off_at = None
        return answers, StepRecord.concatenate(records, self.net.params.n_outputs)

    @property
    def _decide_at(self) -> int | None:
        return None if self._onset is None else self._onset + 1 + self.readout_steps

    def _take_reward(self, n: int) -> np.ndarray:
        """The reward row of the next ``n`` steps: the pending sum as one impulse at the first."""
        r = np.zeros(n)
        if self._pending_reward:
            r[0] = float(np.clip(self._pending_reward, -MAX_ABS_REWARD, MAX_ABS_REWARD))
            if r[0] != self._pending_reward:
                self.counts["reward_clipped"] += 1
            self._pending_reward = 0.0
        return r

    def _decide(self, now: int) -> Answer:
        activity = np.concatenate(self._window).mean(axis=0)
        action = int(np.argmax(activity))
        self.net.set_action_feedback(action)
        self._feedback_off_at = now + self.feedback_steps
        self._onset = None
        self._window = []
        self.counts["answers"] += 1
        return Answer(self.trial, self._stimulus, action, activity)
