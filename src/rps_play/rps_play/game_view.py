"""What the play page shows of the game, kept from the game's topics (no ROS).

The count, the robot's move and sentence, its face, the move the gesture node read, the
trials so far with their feedback, the errors per minute and the learner's 9 x 3 pathways.  The
page is evaluation code and may know the rules (Table I, ``rps_common.rules``): it marks the
correct cells and judges each trial; the learner never sees any of it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from rps_common.gesture_data import CLASSES
from rps_common.protocol import PAIR_WINDOW
from rps_common.vocabulary import N_ACTIONS, N_STIMULI, Move, Outcome, stimulus_moves
from rps_motion.choreography import COUNT_WORDS, FACE_HAPPY, FACE_SAD

from rps_common import rules

ANSWER_WINDOW = 2 * PAIR_WINDOW  # s after "go" an answer still belongs to the trial (as rps_session.summary)
TRIALS_SHOWN = 30  # rows of the trial table sent to the page (the newest)
FACES = {FACE_HAPPY: "happy", FACE_SAD: "sad"}


@dataclass
class Trial:
    """One trial as the page shows it."""

    trial: int
    t_go: float
    robot_move: str
    tutor_move: str | None = None
    answer: str | None = None
    correct: bool | None = None
    feedback: float = 0.0


def stimulus_labels() -> list[str]:
    """The 9 stimuli in the learner's order, as "robot / you"."""
    return [f"{r.word} / {t.word}" for r, t in (stimulus_moves(i) for i in range(N_STIMULI))]


def answer_labels() -> list[str]:
    return [o.sentence for o in Outcome]


class GameView:
    """The game as the page sees it; every ``on_*`` takes a message's content and its time (s)."""

    def __init__(self) -> None:
        self.count = ""
        self.sentence = ""
        self.face = "neutral"
        self.robot_move: str | None = None
        self.tutor_move: str | None = None  # the last move the gesture node read
        self.trials: list[Trial] = []
        self.pathways = np.zeros((N_STIMULI, N_ACTIONS))
        self.start: float | None = None
        self.version = 0  # bumped on every change: the page is sent a new state only then

    def _changed(self) -> None:
        self.version += 1

    def on_speech(self, text: str, t: float) -> None:
        words = text.strip()
        if words.lower() in COUNT_WORDS:
            self.count = words.lower()
            if self.count == COUNT_WORDS[0]:  # a new trial's count: the last answer is over
                self.sentence = ""
                self.robot_move = None
        else:
            self.sentence = words
        self._changed()

    def on_robot_move(self, move: str, t: float) -> None:
        if self.start is None:
            self.start = t
        self.robot_move = move
        self.trials.append(Trial(len(self.trials), round(t - self.start, 2), move))
        self._changed()

    def current(self, t: float, window: float) -> Trial | None:
        """The last trial, when ``t`` is at most ``window`` s after its "go"."""
        if not self.trials:
            return None
        trial = self.trials[-1]
        return trial if t - (self.start or 0.0) - trial.t_go <= window else None

    def on_tutor_move(self, move: str, t: float) -> None:
        self.tutor_move = move
        trial = self.current(t, PAIR_WINDOW)
        if trial is not None and trial.tutor_move is None:
            trial.tutor_move = move
            self._judge(trial)
        self._changed()

    def on_answer(self, word: str, t: float) -> None:
        trial = self.current(t, ANSWER_WINDOW)
        if trial is not None and trial.answer is None:
            trial.answer = word
            self._judge(trial)
        self._changed()

    def _judge(self, trial: Trial) -> None:
        if trial.tutor_move and trial.answer:
            try:
                should = rules.outcome(Move.from_word(trial.robot_move), Move.from_word(trial.tutor_move))
                trial.correct = should == Outcome.from_word(trial.answer)
            except ValueError:
                trial.correct = None

    def on_reward(self, reward: float, t: float) -> None:
        if not math.isfinite(reward):
            return
        if self.trials:
            self.trials[-1].feedback = round(self.trials[-1].feedback + reward, 4)
        self._changed()

    def on_face(self, command: str, t: float) -> None:
        self.face = FACES.get(command.strip(), "neutral")
        self._changed()

    def on_pathways(self, values: list[float] | np.ndarray) -> None:
        arr = np.asarray(values, dtype=np.float64)
        if arr.size != N_STIMULI * N_ACTIONS or not np.all(np.isfinite(arr)):
            raise ValueError(f"pathways: {arr.size} values (need {N_STIMULI * N_ACTIONS}, all finite)")
        self.pathways = arr.reshape(N_STIMULI, N_ACTIONS)
        self._changed()

    def errors_per_minute(self) -> list[int]:
        """Wrong answers in each minute since the first trial."""
        if not self.trials:
            return []
        minutes = [0] * (int(self.trials[-1].t_go // 60) + 1)
        for trial in self.trials:
            if trial.correct is False:
                minutes[int(trial.t_go // 60)] += 1
        return minutes

    def state(self) -> dict:
        """Everything the page shows, as JSON-ready values."""
        judged = [t for t in self.trials if t.correct is not None]
        return {
            "type": "state", "count": self.count, "sentence": self.sentence, "face": self.face,
            "robot_move": self.robot_move, "tutor_move": self.tutor_move,
            "trial_count": len(self.trials), "errors": sum(1 for t in judged if not t.correct),
            "judged": len(judged), "errors_per_minute": self.errors_per_minute(),
            "trials": [asdict(t) for t in self.trials[-TRIALS_SHOWN:]],
            "pathways": np.round(self.pathways, 4).tolist(),
        }  # fmt: skip


def rules_view() -> dict:
    """The labels of the pathways, which cell is correct (for "show the rules") and the classes
    "teach me your hand" asks for, in order."""
    return {"type": "rules", "stimuli": stimulus_labels(), "answers": answer_labels(),
            "correct": rules.correct_mask().astype(int).tolist(), "teach_classes": list(CLASSES)}  # fmt: skip
