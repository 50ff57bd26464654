"""``rps-train-elm --front-end landmarks``: train the landmark ELM on a person's frames.

    rps-train-elm --front-end landmarks --data DIR [--data DIR2 ...] --out MODEL [--beside-shipped]
                  [--synthetic N] [--hidden 1000] [--alpha 1e-3] [--seed 0] [--holdout 0.2]

The paper's preliminary teaching phase: the frames a person showed (``rps-collect-gestures``,
folders ``rock/ paper/ scissors/ none/``) are read by the hand landmarker once, and an ELM is
fitted on their landmarks in well under a second.  ``--beside-shipped`` adds the shipped
model's own training hands (kinematic hands and the landmarks of rendered frames,
``models/landmark_training.npz``); ``--synthetic N`` adds N fresh kinematic hands of each class.
A stratified share of each folder is held out and its accuracy printed before the model is
refitted on every frame and saved.  Frames of a move in which no hand is found are counted and
left out of the fit (they cannot teach the ELM anything).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from rps_common import cli
from rps_perception import training
from rps_perception.dataset import DatasetError, list_images, read_rgb
from rps_perception.elm import ExtremeLearningMachine, ModelFileError
from rps_perception.hand_kinematics import MOVES, NONE, sample_poses
from rps_perception.hand_landmarker import HandLandmarker
from rps_perception.landmark_classifier import (
    ALPHA,
    HIDDEN,
    MIN_PALM_SCORE,
    LandmarkClassifier,
    train_landmark_model,
)
from rps_perception.landmark_models import LandmarkModelError, models_dir

TRAINING_SET = "landmark_training.npz"  # the shipped model's training hands: points and labels


def shipped_training_set() -> tuple[list[np.ndarray], list[str]]:
    """(points, labels) the shipped landmark model was trained on."""
    path = models_dir() / TRAINING_SET
    try:
        with np.load(path, allow_pickle=False) as data:
            points, labels = data["points"].astype(np.float64), data["labels"].astype(str)
    except (OSError, ValueError, KeyError, EOFError) as exc:
        raise ModelFileError(f"{path}: not a readable landmark training set ({exc})") from None
    return list(points), list(labels)


def save_training_set(path: Path, points: list[np.ndarray], labels: list[str]) -> Path:
    """Write hands' points (float16: a tenth of a pixel at palm size 100) and labels."""
    np.savez_compressed(path, points=np.asarray(points, np.float16), labels=np.asarray(labels))
    return path


def folder_landmarks(items: list[tuple[Path, str]], landmarker: HandLandmarker, progress=None
                     ) -> tuple[list[np.ndarray | None], list[str]]:  # fmt: skip
    """Each image's hand landmarks (None where no hand is found) and label.  Images are read as
    they are: the palm detector letterboxes any size itself.  An image that cannot be read stops
    training with an error naming it (DatasetError)."""
    points, labels = [], []
    for path, label in items:
        hand = landmarker.find(read_rgb(path))
        points.append(None if hand is None else hand.points)
        labels.append(label)
        if progress is not None:
            progress(1)
    return points, labels


def held_out_accuracy(clf: LandmarkClassifier, points: list, labels: list[str]) -> dict:
    """Accuracy and per-class recall of ``clf`` on held-out frames' landmarks (no hand: none)."""
    read = [NONE if p is None else clf.read_points(p).label for p in points]
    classes = [c for c in (*MOVES, NONE) if c in labels]
    right = np.array([r == lab for r, lab in zip(read, labels, strict=True)])
    per_class = {c: float(right[[lab == c for lab in labels]].mean()) for c in classes}
    confusion = {c: {r: int(sum(1 for x, lab in zip(read, labels, strict=True) if lab == c and x == r))
                     for r in (*MOVES, NONE)} for c in classes}  # fmt: skip
    return {"accuracy": float(right.mean()) if len(right) else float("nan"), "n": len(right),
            "per_class": per_class, "confusion": confusion}  # fmt: skip


@dataclass
class Taught:
    """A landmark model trained on folders of frames, and what the training measured."""

    model: ExtremeLearningMachine
    report: dict
    points: list[np.ndarray]  # every hand trained on (the extra hands first), and their labels
    labels: list[str]


def train_on_folders(folders: list[list[tuple[Path, str]]], landmarker: HandLandmarker,
                     extra_points: list[np.ndarray] = (), extra_labels: list[str] = (), hidden: int = HIDDEN,
                     alpha: float = ALPHA, seed: int = 0, holdout: float = 0.2, progress=None,
                     known: dict[str, np.ndarray | None] | None = None) -> Taught:  # fmt: skip
    """Read each folder's hands, hold out a stratified share of each for the accuracy, fit, then
    refit on every hand (``extra_points`` too) and return the model with its report.  ``known``:
    images' landmarks already read (by path; None: no hand), not read again.  ValueError when
    fewer than two classes have a hand to learn from."""
    t0 = time.perf_counter()
    known = known or {}
    read = []
    for items in folders:
        todo = [(p, lab) for p, lab in items if str(p) not in known]
        points, _ = folder_landmarks(todo, landmarker, progress)
        found = dict(zip((str(p) for p, _ in todo), points, strict=True)) | known
        read.append(([found[str(p)] for p, _ in items], [lab for _, lab in items]))
    landmarks_s = time.perf_counter() - t0
    train_p, train_l, test_p, test_l = list(extra_points), list(extra_labels), [], []
    no_hand: dict[str, int] = {}
    for items, (points, labels) in zip(folders, read, strict=True):
        index = {str(p): k for k, (p, _) in enumerate(items)}
        train_items, test_items = training.split(items, holdout, seed)
        for k in (index[str(p)] for p, _ in train_items):
            if points[k] is None:
                no_hand[labels[k]] = no_hand.get(labels[k], 0) + 1
            else:
                train_p.append(points[k])
                train_l.append(labels[k])
        test_p += [points[index[str(p)]] for p, _ in test_items]
        test_l += [labels[index[str(p)]] for p, _ in test_items]
    if len(set(train_l)) < 2:
        raise ValueError("fewer than two classes with a hand found to train on")
    t1 = time.perf_counter()
    model = train_landmark_model(train_p, train_l, hidden, alpha, seed)
    fit_s = time.perf_counter() - t1
    report: dict = {"frames": sum(map(len, folders)), "train": len(train_l), "held_out": len(test_l),
                    "no_hand_in_training_frames": no_hand, "landmarks_s": round(landmarks_s, 2),
                    "fit_s": round(fit_s, 3)}  # fmt: skip
    all_p, all_l = train_p, train_l
    if test_l:
        report["held_out_accuracy"] = held_out_accuracy(LandmarkClassifier(model, landmarker=landmarker),
                                                        test_p, test_l)  # fmt: skip
        found = [(p, lab) for p, lab in zip(test_p, test_l, strict=True) if p is not None]
        all_p, all_l = train_p + [p for p, _ in found], train_l + [lab for _, lab in found]
        model = train_landmark_model(all_p, all_l, hidden, alpha, seed)
    return Taught(model, report, all_p, all_l)


def main(argv: list[str] | None = None) -> int:
    ap = cli.Parser(prog="rps-train-elm --front-end landmarks", description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=cli.existing, action="append", default=[],
                    help="image folder with rock/ paper/ scissors/ none/ (repeat it to train on several)")
    ap.add_argument("--out", required=True, type=cli.out_file, help="model file to write (.npz)")
    ap.add_argument("--beside-shipped", action="store_true", help="add the shipped model's training hands")
    ap.add_argument("--synthetic", type=cli.integer(0, 1_000_000), default=0,
                    help="add this many fresh kinematic hands of each class")  # fmt: skip
    ap.add_argument("--hidden", type=cli.integer(1, 20_000), default=HIDDEN,
                    help=f"ELM hidden units (default {HIDDEN})")  # fmt: skip
    ap.add_argument("--alpha", type=cli.number(0, 1e6, lo_open=True), default=ALPHA,
                    help=f"ridge penalty (default {ALPHA})")  # fmt: skip
    ap.add_argument("--seed", type=cli.integer(0, 2**31 - 1), default=0,
                    help="seed of the hidden layer, the split and --synthetic")  # fmt: skip
    ap.add_argument("--holdout", type=cli.number(0, 0.9), default=0.2,
                    help="share held out for the accuracy (default 0.2)")  # fmt: skip
    ap.add_argument("--save-training-set", type=cli.out_file, default=None,
                    help="also write every hand trained on (points, labels) to this .npz (what --beside-shipped reads)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if not 0.0 <= args.holdout < 1.0:
        ap.error("--holdout must be in [0, 1)")
    if args.synthetic < 0 or args.hidden < 1:
        ap.error("--synthetic must be >= 0 and --hidden >= 1")
    if not (args.data or args.beside_shipped or args.synthetic):
        ap.error("nothing to train on: give --data, --beside-shipped or --synthetic")
    try:
        folders = [list_images(d) for d in args.data]
        landmarker = HandLandmarker(min_palm_score=MIN_PALM_SCORE)
        extra_points, extra_labels = shipped_training_set() if args.beside_shipped else ([], [])
        if args.synthetic:
            poses = sample_poses(args.synthetic, args.seed)
            extra_points += [p.points for p in poses]
            extra_labels += [p.label for p in poses]
        bar = tqdm(total=sum(map(len, folders)), unit="img", desc="landmarks", disable=args.quiet or not folders)
        taught = train_on_folders(folders, landmarker, extra_points, extra_labels, args.hidden, args.alpha,
                                  args.seed, args.holdout, bar.update)  # fmt: skip
        bar.close()
    except (DatasetError, ModelFileError, LandmarkModelError, ValueError, OSError) as exc:
        print(f"rps-train-elm: {exc}", file=sys.stderr)
        return 2
    report = taught.report
    if "held_out_accuracy" in report:
        result = report["held_out_accuracy"]
        print(f"held-out accuracy {result['accuracy']:.4f} on {result['n']} frames; per class: "
              + ", ".join(f"{c} {v:.3f}" for c, v in result["per_class"].items()))  # fmt: skip
    model = taught.model
    model.meta.update(data=[str(d) for d in args.data], beside_shipped=args.beside_shipped,
                      synthetic=args.synthetic, report=report)  # fmt: skip
    model.save(args.out)
    if args.save_training_set is not None:
        save_training_set(args.save_training_set, taught.points, taught.labels)
    print(json.dumps(report))
    print(f"model: {args.out} (landmarks {report['landmarks_s']:.1f} s, fit {report['fit_s']:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
