"""The simulated person at the table (no ROS): hears, shows, sees, judges, touches.

At "go" the tutor shows a move to the robot's eye for ``show_duration``, and for at least
``min_show_frames`` camera frames (one rendered scene, re-published every camera frame);
otherwise the eye sees the scene without a hand.  The move is picked and its scene rendered
while the robot counts ("one", "two", "three"), so that the showing starts at "go" at once.
It reads the robot's move from the hand joints, judges the spoken answer by the rules (Table I),
and after the feedback delay presses the left forearm (right answer) or the right one (wrong
answer), following :class:`TutorPolicy`: delays, missing and wrong feedback, varying intensity,
habituation.  A touch of strength |r| presses a patch of taxels at pressure min(|r|, 1) for
max(|r|, 1) x ``press_duration`` s, so the skin reader's reward is |r|.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
from rps_common.topics import SKIN_TAXEL_VALUES as N_TAXEL_VALUES
from rps_common.vocabulary import N_MOVES, Move, Outcome
from rps_motion.choreography import COUNT_WORDS as ROBOT_WORDS

from rps_common import rules
from rps_tutor_sim.hand_renderer import render_scene
from rps_tutor_sim.tutor_policy import TutorPolicy, decide_feedback

PATCH_TAXELS = 24  # taxels under a fingertip press (two triangles of 12)
COUNT_WORDS = tuple(w for w in ROBOT_WORDS if w != "go")  # the robot's count before "go"


@dataclass
class Press:
    """A planned touch."""

    side: str  # "left" (reward) or "right" (punishment)
    start: float
    duration: float
    pressure: float  # 0..1
    taxels: np.ndarray  # indices pressed


@dataclass(frozen=True)
class Judgement:
    """What the tutor made of one answer: the ground truth the robot never sees."""

    t: float  # s, when the answer was heard
    robot: Move  # the robot's move, read from its hand
    shown: Move  # the move the tutor showed
    heard: Outcome  # the answer it heard
    right: Outcome  # the answer the rules give for (robot, shown)
    decision: str  # "give" (feedback as deserved), "forget" (none) or "err" (the wrong sign)
    delay: float  # s from the answer to the touch (drawn also when forgotten)
    reward: float  # signed |r| of the touch: > 0 left forearm, < 0 right; 0 when forgotten

    @property
    def correct(self) -> bool:
        """The answer is right for the moves as they were."""
        return self.heard == self.right

    def to_json(self) -> str:
        """The message of ``/tutor_sim/judgement``."""
        return json.dumps({"t": round(self.t, 3), "robot": self.robot.word, "shown": self.shown.word,
                           "heard": self.heard.word, "right": self.right.word, "correct": self.correct,
                           "decision": self.decision, "delay_s": round(self.delay, 3),
                           "reward": round(self.reward, 4)})  # fmt: skip

    def describe(self) -> str:
        """One log line."""
        verdict = "right" if self.correct else "wrong"
        what = {"give": f"touch {self.reward:+.2f} in {self.delay:.2f} s", "forget": "no touch (forgotten)",
                "err": f"touch {self.reward:+.2f} in {self.delay:.2f} s (wrong sign)"}[self.decision]  # fmt: skip
        return (f"robot {self.robot.word}, shown {self.shown.word}; heard {self.heard.word}, "
                f"{verdict} (rules: {self.right.word}); {what}")  # fmt: skip


@dataclass(frozen=True)
class TutorTiming:
    """How the simulated person acts (seconds)."""

    show_duration: float = 1.5  # the hand is held up about 1.5 s (DESIGN.md, the game loop)
    min_show_frames: int = 8  # and until the eye has been sent this many frames of it: a person keeps
    #   the hand up until the robot has seen it.  On a loaded 2-core machine at 10x the tutor node's
    #   camera timer fell so far behind that a showing of 1.5 s got one frame, and the
    #   gesture node needs 4 in a row (stable_frames); 8 leaves room for a misread frame or two
    press_duration: float = 1.0  # a touch of |r| = 1 lasts 1 s at full pressure


class SimulatedTutor:
    """Event-driven core of the tutor node."""

    def __init__(self, policy: TutorPolicy | None = None, seed: int = 0, timing: TutorTiming | None = None) -> None:
        self.policy = policy or TutorPolicy()
        self.policy.validate()
        self.timing = timing or TutorTiming()
        self.rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x7475746F72])))
        self.move: Move | None = None
        self.robot_move: Move | None = None
        self.show_until = -1.0
        self.hand_frame: np.ndarray | None = None
        self.frames_shown = 0  # camera frames of the current showing so far
        self.empty_frame = render_scene(None, self.rng).image
        self._next: tuple[Move, np.ndarray, np.ndarray] | None = None  # the move and scenes of the
        #   next showing (hand, then the empty scene after it), made while the robot counts
        self.presses: list[Press] = []
        self.judged = True
        self.log: list[Judgement] = []

    def hear(self, text: str, t: float) -> Move | Judgement | None:
        """Something was said on /iSpeak at ``t``.  Returns the move the tutor starts showing (at
        "go"), or its judgement of an answer, or None."""
        word = text.strip().lower()
        if word in COUNT_WORDS and self._next is None:
            self._next = self._prepare()
            return None
        if word == "go":
            self.move, self.hand_frame, self.empty_frame = self._next or self._prepare()
            self._next = None
            self.show_until = t + self.timing.show_duration
            self.frames_shown = 0
            self.judged = False
            self.robot_move = None
            return self.move
        answer = Outcome.from_sentence(text)
        if answer is not None and not self.judged and self.move is not None and self.robot_move is not None:
            self.judged = True
            right = rules.outcome(self.robot_move, self.move)
            fb = decide_feedback(self.policy, answer == right, t, self.rng)
            decision = "forget" if not fb.given else ("err" if fb.wrong else "give")
            judgement = Judgement(t, self.robot_move, self.move, answer, right, decision, fb.delay, fb.reward)
            self.log.append(judgement)
            if fb.given and fb.reward != 0.0:
                strength = abs(fb.reward)
                start = int(self.rng.integers(0, N_TAXEL_VALUES - PATCH_TAXELS))
                self.presses.append(
                    Press(
                        "left" if fb.reward > 0 else "right",
                        t + fb.delay,
                        max(strength, 1.0) * self.timing.press_duration,
                        min(strength, 1.0),
                        np.arange(start, start + PATCH_TAXELS),
                    )  # fmt: skip
                )
            return judgement
        return None

    def _prepare(self) -> tuple[Move, np.ndarray, np.ndarray]:
        """Pick the next move and render its scene and the empty scene after it (tens of ms: done
        while the robot counts, not at "go")."""
        move = Move(int(self.rng.integers(N_MOVES)))
        hand = render_scene(move, self.rng).image
        return move, hand, render_scene(None, self.rng).image

    def see_robot_hand(self, move: Move) -> None:
        """The robot's hand shows ``move`` (read from /joint_states after "go")."""
        self.robot_move = move

    def showing(self, t: float) -> bool:
        """The hand is held up to the camera at ``t``: within ``show_duration`` of "go", or until
        ``min_show_frames`` frames of it have been taken (:meth:`frame`)."""
        return self.hand_frame is not None and (
            t <= self.show_until or self.frames_shown < self.timing.min_show_frames
        )  # fmt: skip

    def frame(self, t: float) -> np.ndarray:
        """What the robot's eye sees at ``t`` (rgb8, 240 x 320); a frame of the hand counts as shown."""
        if self.showing(t):
            self.frames_shown += 1
            return self.hand_frame
        return self.empty_frame

    def skin(self, t: float) -> list[tuple[str, np.ndarray]]:
        """Forearm arrays being pressed at ``t`` (none when nobody touches the robot)."""
        out = []
        self.presses = [p for p in self.presses if t < p.start + p.duration]
        for p in self.presses:
            if p.start <= t:
                values = np.zeros(N_TAXEL_VALUES, np.float32)
                values[p.taxels] = 255.0 * p.pressure
                out.append((p.side, values))
        return out
