"""Training the gesture ELM from an image folder, and measuring it.

Labels belong to images, not to regions: an image of rock may also show a face.  So training
alternates (a multiple-instance scheme): the hand region of each hand image is first taken to be
its largest skin region, an ELM is fitted, then each hand image's region is re-chosen as the one
the ELM finds most like its label, and the regions apart from it (faces, walls, arms) become
examples of "none", as does every region of a "none" image.  Three rounds settle it.

An image that comes with a hand mask (``DIR/masks/<class>/<stem>.png``, which
``rps-render-hands --masks`` writes, or one you drew for a photo) needs no guessing: the
region overlapping the hand most (IoU > 0.5) is the hand, regions far from it are none, and
regions in between (parts of the hand, the hand merged with a wall) are left out.

A candidate whose palm was moved off its widest point (a hand on its forearm) is also described
about that point (``Candidate.other_palm``).  Which of its two palms is the hand's is chosen the
same way, by the rounds: first its own palm, then the one the ELM finds more like the label; the
other is left out.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from multiprocessing import get_context
from pathlib import Path

import cv2
import numpy as np

from rps_perception.classifier import NONE, WORK_SCALE, GestureClassifier, frame_candidates
from rps_perception.committee import ELMCommittee, MemberSpec
from rps_perception.dataset import CLASSES, fit_to_camera, read_hand_mask, read_rgb
from rps_perception.features import HOG_MIRROR, N_FEATURES, N_OUTER_FEATURES, N_SHAPE_FEATURES

ROUNDS = 3
# The shipped classifier: an ELM on the 67 shape measures, one on the 324 HOG values of the whole
# crop and one on the 324 of the inner patch, scored by one joint output layer (committee.py).
# Three members read more than two or one; units cost training time as their square, and 2500
# each keeps training on 5000 unmasked images under 30 s on 2 cores.  The HOG members' hidden
# layers are blind to a left-right mirror of the patch (a left and a right hand are the same
# move).  The comparisons: docs/skin_constants.md
COMMITTEE = (
    MemberSpec("shape", 0, N_SHAPE_FEATURES, n_hidden=2500),  # 67 inputs: no projection needed
    MemberSpec("hog", N_SHAPE_FEATURES, N_OUTER_FEATURES, n_hidden=2500, n_components=64,
               mirror=HOG_MIRROR),  # 64 of 324 axes hold most of the HOG's variance, and make the
    #   member 5x cheaper to evaluate
    MemberSpec("inner_hog", N_OUTER_FEATURES, N_FEATURES, n_hidden=2500, n_components=64, mirror=HOG_MIRROR,
               layer_seed=1),  # the outer HOG member's random layer (the same sizes): read once, it
    #   stays in the cache for both
)
SHAPE_HOG = (
    MemberSpec("shape", 0, N_SHAPE_FEATURES, n_hidden=3000),
    MemberSpec("hog", N_SHAPE_FEATURES, N_OUTER_FEATURES, n_hidden=3000, n_components=100),
)  # two members, no inner HOG: the smaller committee, for comparison
SINGLE = (MemberSpec("all", 0, N_FEATURES, n_hidden=4000, n_components=150),)  # one ELM on every
#   feature, for comparison: 150 of 391 principal axes keep 93 % of the variance
GROUPS = {"shape+hog+inner": COMMITTEE, "shape+hog": SHAPE_HOG, "all": SINGLE}
DEFAULT_GROUPS = "shape+hog+inner"
ALPHA = 1e-2  # ridge penalty relative to the mean of diag(H^T H) (docs/skin_constants.md)
CLASS_BALANCE = 0.7  # examples are weighted by (1 / class frequency) ** this: none regions outnumber
#   each hand class about 4 to 1, and unweighted, found hands are called none; 0.7 keeps none
#   recall near 0.98 (docs/skin_constants.md)


@dataclass
class Sample:
    """The candidates of one labelled image."""

    path: str
    label: str
    feats: np.ndarray  # (k, N_FEATURES)
    boxes: np.ndarray  # (k, 4) x, y, w, h of each candidate in the image
    ious: np.ndarray | None = None  # (k,) overlap of each candidate with the image's hand mask, if it has one
    alt_of: np.ndarray | None = None  # (k,) for a row that is another candidate's other palm, that
    #   candidate's row, -1 for the others (classifier.frame_candidates); None: no other palms
    weight: float = 1.0  # how much each of its examples counts in the fit, against other images'
    #   (rps-train-elm --weights: a few photos of one's own hand beside thousands of rendered frames)


JOINT_OUTPUT = True  # the committee's scores from one output layer fitted over all the members'
#   hidden units (committee.py), not the mean of the members' own: about a point better (docs/skin_constants.md).
#   Fitting it costs a Gram matrix of 7500 units instead of three of 2500
RECHOICE_UNITS = 0.5  # share of each member's hidden units in the multiple-instance rounds before
#   the last (images without masks), which only choose each image's hand region: a third less
#   time at the same accuracy (docs/skin_constants.md)
NONE_SHARE = 0.5  # share of the "none" examples each fit sees, drawn at random (seeded), their
#   weights divided by it: the fit's time is that of its rows, and half loses nothing (docs/skin_constants.md)
MIN_NONE_ROWS = 5000  # but a fit keeps this many none examples while it has them: a small set
#   (photos of one's own hands) keeps all of its few
MASK_HAND_IOU = 0.5  # with a mask: the candidate overlapping the hand most, if by this much, is the hand
MASK_NONE_IOU = 0.05  # candidates overlapping the hand less than this are examples of "none"; those
#   between are parts of the hand or the hand merged with something, and are left out


def candidate_ious(cands: Sequence, hand: np.ndarray) -> np.ndarray:
    """Intersection over union of each candidate's region with the boolean ``hand`` mask (camera px)."""
    out = np.zeros(len(cands))
    total = int(hand.sum())
    for k, c in enumerate(cands):
        x, y, w, h = (int(round(v / WORK_SCALE)) for v in c.box)
        region = np.zeros(hand.shape, bool)
        big = cv2.resize(c.mask, (max(w, 1), max(h, 1)), interpolation=cv2.INTER_NEAREST) > 0
        x0, y0, x1, y1 = max(x, 0), max(y, 0), min(x + w, hand.shape[1]), min(y + h, hand.shape[0])
        if x1 > x0 and y1 > y0:
            region[y0:y1, x0:x1] = big[y0 - y : y1 - y, x0 - x : x1 - x]
        inter = int((region & hand).sum())
        out[k] = inter / max(int(region.sum()) + total - inter, 1)
    return out


def _extract_one(item: tuple[str, str]) -> Sample:
    path, label = item
    cands, feats, alt_of = frame_candidates(fit_to_camera(read_rgb(path)))
    hand = read_hand_mask(path, label)
    ious = None if hand is None else candidate_ious(cands, hand)
    return Sample(path, label, feats, boxes_of(cands), ious, alt_of)


def boxes_of(cands: Sequence) -> np.ndarray:
    """(k, 4) boxes of candidates."""
    return np.array([c.box for c in cands], np.int64).reshape(len(cands), 4)


def _overlaps(boxes: np.ndarray, k: int) -> np.ndarray:
    """Which boxes intersect box ``k`` (itself included)."""
    x, y, w, h = boxes[k]
    bx, by, bw, bh = boxes.T
    return (bx < x + w) & (x < bx + bw) & (by < y + h) & (y < by + bh)


def extract(
    items: Sequence[tuple[Path, str]], workers: int = 0, progress: Callable[[int], None] | None = None
) -> list[Sample]:
    """Candidate features of every image; ``workers`` processes (0 = all cores)."""
    jobs = [(str(p), c) for p, c in items]
    cv2.setNumThreads(1)  # as GestureClassifier does: the same features every run (forked workers inherit it)
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(jobs) < 64:
        out = []
        for job in jobs:
            out.append(_extract_one(job))
            if progress:
                progress(1)
        return out
    with get_context("fork").Pool(workers) as pool:
        out = []
        for s in pool.imap(_extract_one, jobs, chunksize=32):
            out.append(s)
            if progress:
                progress(1)
        return out


def class_weights(y: np.ndarray, balance: float = CLASS_BALANCE, weight: np.ndarray | None = None) -> np.ndarray:
    """Per-example weights (1 / class frequency) ** ``balance``: 0 = plain least squares, 1 = every
    class counts the same in total.  With ``weight`` (each example's own, :attr:`Sample.weight`),
    a class's frequency is the sum of its examples' weights, and each weight multiplies its
    example's: a class then counts as much whichever images it comes from."""
    _, inverse = np.unique(y, return_inverse=True)
    weight = np.ones(len(inverse)) if weight is None else np.asarray(weight, np.float64)
    totals = np.bincount(inverse, weights=weight)  # with weights of 1: the counts, exactly
    return weight * (1.0 / totals[inverse]) ** balance


def fit(samples: Sequence[Sample], members: Sequence[MemberSpec] = COMMITTEE, alpha: float = ALPHA, seed: int = 0,
        rounds: int = ROUNDS, balance: float = CLASS_BALANCE, joint: bool = JOINT_OUTPUT,
        none_share: float = NONE_SHARE) -> ELMCommittee:  # fmt: skip
    """Fit the committee of ELMs ``members`` with the multiple-instance rounds described in the
    module docstring; with ``joint``, the last round also fits the joint output layer.  Each fit
    sees a share ``none_share`` of the "none" examples (see NONE_SHARE), drawn with ``seed``."""
    classes = [c for c in CLASSES if c == NONE or any(s.label == c for s in samples)]
    if NONE not in [s.label for s in samples]:
        raise ValueError("training needs examples of 'none' (a none/ folder)")
    # the rows each hand image's hand is chosen from: without a mask every candidate's; with one,
    # the hand's own palm and its other palm (none when no candidate overlaps the hand enough)
    pools = [_choice_pool(s) if s.label != NONE else np.zeros(0, np.int64) for s in samples]
    # to start with: the largest region, or the hand by its mask about its own palm
    choice = [int(p[0]) if len(p) else None for p in pools]
    # the hand images whose hand is re-chosen between rounds: those with more than one row to choose from
    redo = [i for i, p in enumerate(pools) if len(p) > 1]
    last = rounds - 1 if redo else 0  # with every hand fixed, one round is all
    # the rounds before the last only re-choose hand regions: a committee with a share of the
    # units (RECHOICE_UNITS) and no joint layer does that
    chooser = [replace(m, n_hidden=max(1, round(m.n_hidden * RECHOICE_UNITS))) for m in members]
    if not 0 < none_share <= 1:
        raise ValueError(f"none_share={none_share} must be in (0, 1]")
    rng = np.random.Generator(np.random.PCG64(seed))  # which none examples each round's fit sees
    for rnd in range(rounds):
        final = rnd == last
        model = ELMCommittee(members if final else chooser, alpha=alpha, random_state=seed,
                             joint_output=joint and len(members) > 1 and final)  # fmt: skip
        xs, ys, ws = [], [], []
        for s, ch in zip(samples, choice, strict=True):
            n_rows = len(ys)
            _examples_of(s, ch, rnd, xs, ys)
            ws += [s.weight] * (len(ys) - n_rows)
        y = np.array(ys)
        keep, weights = _some_of_none(y, class_weights(y, balance, np.array(ws)), none_share, rng)
        model.fit(np.concatenate(xs)[keep], y[keep], classes=classes, sample_weight=weights)
        if rnd == last:
            break
        idx = {c: i for i, c in enumerate(classes)}
        # all candidates scored in one pass: the hidden layer's weights are read once
        scores = model.decision_function(np.concatenate([samples[i].feats[pools[i]] for i in redo]))
        start = 0
        for i in redo:
            s = samples[i]
            sc = scores[start : start + len(pools[i])]
            start += len(pools[i])
            choice[i] = int(pools[i][np.argmax(sc[:, idx[s.label]] - sc[:, idx[NONE]])])
    model.meta = {"trained_on": len(samples), "rounds": rnd + 1}
    return model


def _examples_of(s: Sample, ch: int | None, rnd: int, xs: list, ys: list) -> None:
    """Append one image's examples in round ``rnd`` (its hand chosen as row ``ch``) to the
    feature blocks ``xs`` and labels ``ys``."""
    if s.label == NONE:
        xs.append(s.feats)
        ys += [NONE] * len(s.feats)
        return
    if s.ious is not None:  # labelled by the mask: far from the hand is none, near is left out
        #   (and so is the hand's palm not chosen: both rows have the hand's IoU)
        if ch is not None:
            xs.append(s.feats[ch : ch + 1])
            ys.append(s.label)
        others = s.feats[s.ious < MASK_NONE_IOU]
        xs.append(others)
        ys += [NONE] * len(others)
        return
    if ch is None:
        return
    xs.append(s.feats[ch : ch + 1])
    ys.append(s.label)
    if rnd > 0 and len(s.feats) > 1:
        # regions apart from the hand are examples of none (a face, a wall); regions that overlap
        # it (the hand merged with a wall, or a part of it) are left out
        others = s.feats[~_overlaps(s.boxes, ch)]
        xs.append(others)
        ys += [NONE] * len(others)


def _some_of_none(y: np.ndarray, weights: np.ndarray, share: float,
                  rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The rows a fit takes (a boolean mask over ``y``): every hand example and a random share of
    the "none" ones, no fewer than MIN_NONE_ROWS of them while there are that many, and the taken
    rows' weights, those of none divided by the share taken (so the weighted objective keeps its
    balance between the classes)."""
    none = y == NONE
    n_none = int(np.count_nonzero(none))
    share = max(share, min(1.0, MIN_NONE_ROWS / max(n_none, 1)))
    if share >= 1.0:
        return np.ones(len(y), bool), weights
    keep = ~none | (rng.random(len(y)) < share)
    return keep, np.where(none, weights / share, weights)[keep]


def _masked_choice(s: Sample) -> int | None:
    """The candidate that is the hand by its mask (about its own palm), or None when none
    overlaps it enough."""
    ious = s.ious if s.alt_of is None else np.where(s.alt_of < 0, s.ious, -1.0)
    if len(ious) == 0 or ious.max() <= MASK_HAND_IOU:
        return None
    return int(np.argmax(ious))


def _choice_pool(s: Sample) -> np.ndarray:
    """The rows a hand image's hand can be: every row without a mask; with one, the hand's own
    palm first and its other palm (if it has one); empty when nothing is the hand."""
    if s.ious is None:
        return np.arange(len(s.feats))
    hand = _masked_choice(s)
    if hand is None:
        return np.zeros(0, np.int64)
    if s.alt_of is None:
        return np.array([hand])
    return np.concatenate([[hand], np.flatnonzero(s.alt_of == hand)])


def evaluate(clf: GestureClassifier, samples: Sequence[Sample]) -> dict:
    """Accuracy, per-class recall and the confusion matrix (rows true, columns predicted)."""
    classes = [c for c in CLASSES if any(s.label == c for s in samples)]
    preds = [clf.decide(s.feats, s.alt_of)[0] for s in samples]
    labels = classes + [c for c in CLASSES if c not in classes and c in preds]
    conf = np.zeros((len(classes), len(labels)), np.int64)
    for s, p in zip(samples, preds, strict=True):
        conf[classes.index(s.label), labels.index(p)] += 1
    per_class = {c: float(conf[i, labels.index(c)] / max(conf[i].sum(), 1)) for i, c in enumerate(classes)}
    return {
        "accuracy": float(np.trace(conf[:, : len(classes)]) / max(conf.sum(), 1)),
        "per_class": per_class,
        "classes": classes,
        "predicted_classes": labels,
        "confusion": conf.tolist(),
        "n": len(samples),
    }


def split(items: Sequence[tuple[Path, str]], holdout: float, seed: int) -> tuple[list, list]:
    """Stratified train / held-out split of (path, class) items."""
    rng = np.random.Generator(np.random.PCG64(seed))
    train, test = [], []
    for cls in CLASSES:
        group = [it for it in items if it[1] == cls]
        order = rng.permutation(len(group))
        n_test = int(round(holdout * len(group)))
        test += [group[i] for i in order[:n_test]]
        train += [group[i] for i in order[n_test:]]
    return train, test

