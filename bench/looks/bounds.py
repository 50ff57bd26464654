"""How far the skin regions, and the committee's scores of them, could take a frame (no rclpy).

A frame's answer can be wrong for one of four reasons, and each asks for a different kind of
change.  With the true hand's mask (the renderer draws it; ``rps-render-hands --masks`` writes
it), :func:`bound_of` makes every look of a frame, scores every candidate as the classifier
scores it (:meth:`GestureClassifier.scored_look`), and records how well the best candidate
overlaps the hand and whether some candidate that holds the hand reads as its true class.  A
misread frame is then one of (:attr:`FrameBound.cause`):

- ``NOT_FOUND``: no candidate of any look holds the hand (IoU under MATCH_IOU): the regions;
- ``MISREAD``: candidates hold it, but none reads as its class: the features and the ELMs;
- ``CHOICE``: one of them reads it right, and the answer is another or none: the choice among
  candidates and looks (:meth:`GestureClassifier.choose`, the margins);
- ``FALSE_HAND``: a hand is read in a frame that shows none.

:func:`summarise` turns them into two upper bounds on frame accuracy: ``found`` (every hand a
candidate holds read right, every frame without a hand read as none) and ``read`` (every hand a
candidate reads right chosen, frames without a hand read as they are now).  ``bench/look_bounds.py``
prints them.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from rps_perception.classifier import NONE, GestureClassifier
from rps_perception.training import MASK_HAND_IOU, candidate_ious

from looks.replay import unforced

MATCH_IOU = MASK_HAND_IOU  # a candidate holds the hand when it overlaps it by this much: the
#   overlap at which training takes a candidate as the hand's example

NOT_FOUND = "no candidate holds the hand"
MISREAD = "candidates hold the hand, none reads its class"
CHOICE = "a candidate reads it right, another answer chosen"
FALSE_HAND = "a hand read where there is none"
CAUSES = (NOT_FOUND, MISREAD, CHOICE, FALSE_HAND)


@dataclass(frozen=True)
class FrameBound:
    """One frame: its true class, the classifier's answer, the best overlap of any candidate of
    any look with the hand (0 without a hand), the look that holds it ("" if none does), and
    whether a candidate holding the hand reads as its true class (its best hand class)."""

    truth: str
    answer: str
    best_iou: float
    best_look: str
    read_right: bool

    @property
    def right(self) -> bool:
        return self.answer == self.truth

    @property
    def cause(self) -> str | None:
        """Why the answer is wrong (one of CAUSES); None when it is right."""
        if self.right:
            return None
        if self.truth == NONE:
            return FALSE_HAND
        if self.best_iou < MATCH_IOU:
            return NOT_FOUND
        return CHOICE if self.read_right else MISREAD


def bound_of(clf: GestureClassifier, rgb: np.ndarray, truth: str, hand: np.ndarray | None = None) -> FrameBound:
    """``rgb``'s answer, and over every look the candidates' overlap with ``hand`` (a boolean mask
    of the frame's size; needed unless ``truth`` is none) and what they read.  Each look is scored
    once: the answer is :meth:`GestureClassifier.choose` over the looks' answers, which is what
    ``classify`` answers (``bench/looks/replay.py`` checks that on every frame)."""
    if truth != NONE and (hand is None or hand.shape != rgb.shape[:2]):
        raise ValueError(f"a {truth} frame needs its hand mask of shape {rgb.shape[:2]}, got "
                         f"{None if hand is None else hand.shape}")  # fmt: skip
    hand = None if truth == NONE else hand.astype(bool)
    classes = clf.model.classes_.tolist()
    best_iou, best_look, read_right = 0.0, "", False
    answers = []  # each look's forced answer: the frame's answer is chosen from them (as classify does)
    for frame in clf.looks(rgb):
        look = clf.scored_look(frame)
        answers.append(unforced(clf, clf.look_answer(look, forced=True)))
        if hand is None or not look.candidates:
            continue
        ious = candidate_ious(look.candidates, hand)
        k = int(np.argmax(ious))
        if ious[k] > best_iou:
            best_iou, best_look = float(ious[k]), frame.name
        holding = ious >= MATCH_IOU
        read_right = read_right or any(classes[c] == truth for c in look.cls[holding].tolist())
    answer = clf.choose(answers[0], iter(answers[1:])).label
    return FrameBound(truth, answer, best_iou, best_look if best_iou >= MATCH_IOU else "", read_right)


@dataclass(frozen=True)
class Bounds:
    """Frame accuracy as it is and its two upper bounds (see the module), the misread frames by
    cause, and for the hands some candidate holds, the look that holds the best one."""

    frames: int
    accuracy: float
    found: float  # every hand a candidate holds read right, every frame without a hand right
    read: float  # every hand a candidate reads right chosen; frames without a hand as now
    causes: dict[str, int]
    best_looks: dict[str, int]


def summarise(bounds: Sequence[FrameBound]) -> Bounds:
    """The bounds over frames (at least one)."""
    if not bounds:
        raise ValueError("summarise needs at least one frame")
    n = len(bounds)
    hands = [b for b in bounds if b.truth != NONE]
    nones = [b for b in bounds if b.truth == NONE]
    found = (len(nones) + sum(b.best_iou >= MATCH_IOU for b in hands)) / n
    read = (sum(b.right for b in nones) + sum(b.read_right for b in hands)) / n
    causes = Counter(b.cause for b in bounds if not b.right)
    looks = Counter(b.best_look for b in hands if b.best_look)
    return Bounds(n, sum(b.right for b in bounds) / n, found, read,
                  {c: causes.get(c, 0) for c in CAUSES}, dict(looks.most_common()))  # fmt: skip
