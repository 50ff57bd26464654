"""The ``landmarks`` front end: MediaPipe's hand landmarks, read by an ELM.

A frame goes through :class:`~rps_perception.hand_landmarker.HandLandmarker` (palm detection
and 21 landmarks; on video the hand is tracked), the landmarks become
:func:`~rps_perception.landmark_features.landmark_features`, and an ELM (the paper's classifier,
:class:`~rps_perception.elm.ExtremeLearningMachine`) scores rock, paper, scissors and "none"
(any other hand pose).  No hand, or a best score that beats the runner-up by no more than
``min_margin``, reads as none.  The answer is a :class:`~rps_perception.classifier.GestureResult`
as the skin front end's is, with the landmarks beside it.

The shipped model (``models/landmark_elm.npz``) is trained on kinematic hands only
(:mod:`rps_perception.hand_kinematics`, ``scripts/train_landmark_model.sh``), never on
photographs; ``rps-train-elm --front-end landmarks`` trains one on a person's own frames.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rps_perception.classifier import GestureResult
from rps_perception.elm import MODEL_FORMAT, ExtremeLearningMachine, ModelFileError, read_model_file
from rps_perception.hand_kinematics import MOVES, NONE, sample_poses
from rps_perception.hand_landmarker import Hand, HandLandmarker
from rps_perception.landmark_features import N_FEATURES, features_of, landmark_features
from rps_perception.landmark_models import models_dir

FRONT_END = "landmarks"
DEFAULT_LANDMARK_MODEL = "landmark_elm.npz"
MIN_MARGIN = 0.1  # best minus runner-up score (one-hot targets): at or below, too unsure to be a move
MIN_PALM_SCORE = 0.55  # above the palm detector's own 0.5: a face in tests/data/real_photos scores 0.51,
#   the real hands there and in MediaPipe's gesture photos 0.55 or more (docs/perception.md)
HIDDEN = 1000  # ELM hidden units: 300 read held-out kinematic hands at 97.1 %, 1000 at 98.1 % (fit 0.4 s)
ALPHA = 1e-3  # ridge penalty, the skin front end's
SYNTHETIC_PER_CLASS = 5000  # kinematic hands of each class in the shipped model's training set
SYNTHETIC_SEED = 0


@dataclass
class LandmarkResult(GestureResult):
    """A GestureResult with the hand's landmarks (None without a hand)."""

    hand: Hand | None = None


def default_landmark_model_path() -> Path:
    """The landmark ELM shipped inside the package (trained on kinematic hands)."""
    return models_dir() / DEFAULT_LANDMARK_MODEL


def load_landmark_model(path: str | Path | None = None) -> ExtremeLearningMachine:
    """The landmark ELM at ``path`` (None: the shipped one); ModelFileError for a file that is not
    one (a skin front-end model included: the message says which front end it is for)."""
    path = Path(path) if path is not None else default_landmark_model_path()
    header, arrays = read_model_file(path)
    if header.get("format") != MODEL_FORMAT:  # the skin front end's committee, or not ours at all
        owner = "a model of the 'skin' front end" if "committee" in str(header.get("format")) else "not an rps ELM"
        raise ModelFileError(f"{path}: {owner}, not of {FRONT_END!r}")
    model = ExtremeLearningMachine.from_state(header, arrays, str(path))
    front_end = model.meta.get("front_end", "skin")
    if front_end != FRONT_END:
        raise ModelFileError(f"{path}: a model of the {front_end!r} front end, not of {FRONT_END!r}")
    if model.n_features_in_ != N_FEATURES:
        raise ModelFileError(f"{path}: takes {model.n_features_in_} features, the landmark front end has {N_FEATURES}")
    return model


def train_landmark_model(points: Sequence[np.ndarray], labels: Sequence[str], hidden: int = HIDDEN,
                         alpha: float = ALPHA, seed: int = 0, meta: dict | None = None,
                         weights: np.ndarray | None = None) -> ExtremeLearningMachine:  # fmt: skip
    """An ELM fitted on hands' (21, 3) landmarks and their labels."""
    x = features_of(list(points))
    model = ExtremeLearningMachine(n_hidden=hidden, alpha=alpha, random_state=seed)
    model.fit(x, np.asarray(labels), classes=[c for c in (*MOVES, NONE) if c in set(labels)], sample_weight=weights)
    model.meta = {"front_end": FRONT_END, "n_features": N_FEATURES, **(meta or {})}
    return model


def synthetic_training_set(per_class: int = SYNTHETIC_PER_CLASS, seed: int = SYNTHETIC_SEED):
    """(points, labels) of the shipped model's kinematic hands."""
    poses = sample_poses(per_class, seed)
    return [p.points for p in poses], [p.label for p in poses]


class LandmarkClassifier:
    """Frames in, GestureResults out, through hand landmarks and an ELM.

    ``track`` reads frames as video (the hand followed from frame to frame, the palm detector
    run only when it is lost); without it every frame is a photo on its own."""

    front_end = FRONT_END

    def __init__(self, model: ExtremeLearningMachine | str | Path | None = None, min_margin: float = MIN_MARGIN,
                 track: bool = False, landmarker: HandLandmarker | None = None,
                 min_palm_score: float = MIN_PALM_SCORE) -> None:  # fmt: skip
        self.model = model if isinstance(model, ExtremeLearningMachine) else load_landmark_model(model)
        self.min_margin = float(min_margin)
        self.track = bool(track)
        self.landmarker = landmarker or HandLandmarker(min_palm_score=min_palm_score)
        self.classes = [str(c) for c in self.model.classes_]
        self.last_ms = 0.0  # the last frame's time, landmarks and ELM

    def hand(self, rgb: np.ndarray) -> Hand | None:
        """The hand that plays in ``rgb`` (tracked when ``track``), or None."""
        return self.landmarker.track(rgb) if self.track else self.landmarker.find(rgb)

    def read_points(self, points: np.ndarray) -> LandmarkResult:
        """The move (21, 3) landmarks show: the best class, unless it beats the runner-up by no
        more than ``min_margin`` (then none)."""
        scores = self.model.decision_function(landmark_features(points)[None])[0]
        order = np.argsort(scores)
        margin = float(scores[order[-1]] - scores[order[-2]]) if len(order) > 1 else float(scores[order[-1]])
        label = self.classes[int(order[-1])] if margin > self.min_margin else NONE
        return LandmarkResult(label, margin, scores=dict(zip(self.classes, map(float, scores), strict=True)))

    def read_hand(self, hand: Hand | None) -> LandmarkResult:
        """The move a hand shows (none without a hand)."""
        if hand is None:
            return LandmarkResult(NONE, -np.inf)
        return replace(self.read_points(hand.points), box=hand.box, hand=hand)

    def classify(self, rgb: np.ndarray) -> LandmarkResult:
        """Classify one (H, W, 3) uint8 rgb frame of any size (an empty one shows no hand);
        ValueError naming the shape and type of anything else."""
        rgb = np.asarray(rgb)
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
            raise ValueError(f"expected an (H, W, 3) uint8 rgb frame, got shape {rgb.shape} of {rgb.dtype}")
        start = time.perf_counter()
        result = self.read_hand(self.hand(rgb) if rgb.size else None)
        self.last_ms = (time.perf_counter() - start) * 1e3
        return result

    def classify_hand(self, rgb: np.ndarray) -> LandmarkResult:
        """A frame known to show a move: the best move class, never none while a hand is found."""
        result = self.classify(rgb)
        if result.hand is None or result.label in MOVES:
            return result
        moves = {c: s for c, s in result.scores.items() if c in MOVES}
        best = max(moves, key=moves.get)
        return LandmarkResult(best, result.margin, result.box, result.scores, hand=result.hand)

    def reset(self) -> None:
        """Forget the tracked hand (a new video, a new person)."""
        self.landmarker.reset()
