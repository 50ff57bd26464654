"""Re-check the classifier's two speed thresholds on labelled frames, after a retrain.

``SPLIT_SKIP_MARGIN`` (colour-split a frame only when no region is already a hand by this
margin) and ``SHAPE_SCREEN_MARGIN`` (describe in full only candidates the shape member does
not call none by more than this) save time without changing answers, but where that holds
moves with the model's calibration.  This scores every candidate of every frame once, then
replays :meth:`GestureClassifier.classify`'s decisions (its retries through the other skin boxes
included) for a grid of both thresholds:

    .venv/bin/python bench/thresholds.py --data DIR [--model MODEL] [--every N]

Use frames the model never saw (e.g. ``rps-render-hands --seed 1 --start 40000``).  A setting
is safe when its accuracy equals the last row's, which scores and describes every candidate.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rps_perception.classifier import NONE, GestureClassifier
from rps_perception.dataset import DatasetError, fit_to_camera, list_images, read_rgb

from rps_perception import classifier as clf_module


@dataclass
class LookScores:
    """The candidates of one skin mask scored both ways: its regions and their other palms come
    first, then the colour parts and theirs."""

    n_regions: int  # rows that are regions or their other palms (the rest are colour-split parts)
    shape: np.ndarray  # (n, n_classes) the shape member's scores (what the screen reads)
    full: np.ndarray  # (n, n_classes) the committee's scores of every candidate, none screened
    alt_of: np.ndarray  # (n,) the row an other palm belongs to, -1 for a candidate's own palm


@dataclass
class FrameScores:
    """One frame's looks: through the classifier's skin box, then through each retry box whose
    regions differ from every earlier look's (``classify`` skips the others)."""

    label: str  # the true class
    looks: list[LookScores]


def look_scores(clf: GestureClassifier, frame: clf_module.FrameRegions) -> LookScores:
    """Every candidate of one skin mask's regions, scored by the shape member and by the committee."""
    regions, region_alt = clf_module.with_other_palms(clf_module.region_candidate_list(frame))
    parts, part_alt = clf_module.with_other_palms(clf_module.part_candidate_list(frame) if frame.split else [])
    alt_of = np.concatenate([region_alt, np.where(part_alt < 0, -1, part_alt + len(regions))])
    feats = clf_module.described_candidates(regions + parts, frame)[1]
    if len(feats) == 0:
        empty = np.zeros((0, len(clf.model.classes_)), np.float32)
        return LookScores(0, empty, empty, np.zeros(0, np.int64))
    shape = clf.model.member_scores(clf.screen_member, feats)
    return LookScores(len(regions), shape, clf.model.decision_function(feats), alt_of)


def frame_scores(clf: GestureClassifier, rgb: np.ndarray, label: str) -> FrameScores:
    """Score every candidate of every look at a frame (the model must be a screening committee)."""
    if clf.screen_member is None:
        raise ValueError("the model has no shape-only member to screen with (a single ELM): nothing to check")
    return FrameScores(label, [look_scores(clf, f) for f in clf.looks(rgb)])


def _replay_look(clf: GestureClassifier, look: LookScores, skip_margin: float,
                 screen_margin: float) -> tuple[str, float, bool, bool, int, int]:  # fmt: skip
    """(answer, its margin, whether it is a colour part, split, candidates scored, of those
    screened out) of one look."""
    full, shape, alt_of = look.full, look.shape, look.alt_of
    kept = clf.margins(shape)[1] >= screen_margin if len(full) else np.zeros(0, bool)
    scores = np.where(kept[:, None], full, shape)
    valid = clf_module.rows_read(alt_of, clf.margins(scores)[1])
    n = look.n_regions
    confident = n > 0 and float(clf.margins(scores[:n][valid[:n]])[1].max(initial=-np.inf)) > skip_margin
    used = n if confident else len(scores)
    rows = np.flatnonzero(valid[:used])
    label, k, margin, _ = clf.decide_scores(scores[rows])
    screened = int(np.count_nonzero(~kept[rows]))
    part = label != NONE and bool(rows[k] >= n)
    return label, margin, part, not confident and used > n, len(rows), screened


def replay(clf: GestureClassifier, f: FrameScores, skip_margin: float,
           screen_margin: float) -> tuple[str, int, int, int, int]:  # fmt: skip
    """(answer, looks split, candidates scored, of those screened out, looks taken) as
    ``classify`` would give them with these two thresholds (its rule for which look's answer is
    taken: :meth:`GestureClassifier.choose`)."""
    if not f.looks:
        return NONE, 0, 0, 0, 0
    tally = [0, 0, 0, 0]  # looks split, candidates scored, screened out, looks taken

    def answer(look: LookScores) -> clf_module.GestureResult:
        label, margin, part, was_split, n_used, n_screened = _replay_look(clf, look, skip_margin, screen_margin)
        for i, v in enumerate((was_split, n_used, n_screened, 1)):
            tally[i] += v
        return clf_module.GestureResult(label, margin, part=part)

    chosen = clf.choose(answer(f.looks[0]), (answer(look) for look in f.looks[1:]))
    return chosen.label, tally[0], tally[1], tally[2], tally[3]


def sweep(clf: GestureClassifier, table: list[FrameScores], skip_margins: list[float],
          screen_margins: list[float]) -> list[dict]:  # fmt: skip
    """Accuracy, looks split per frame and share of candidates screened out for each pair of
    thresholds, and last for (inf, -inf): every candidate scored and described."""
    rows = []
    pairs = [(a, b) for a in skip_margins for b in screen_margins] + [(math.inf, -math.inf)]
    for skip, screen in pairs:
        right = split = screened = described = looks = 0
        for f in table:
            label, n_split, n_used, n_screened, n_looks = replay(clf, f, skip, screen)
            right += label == f.label
            split += n_split
            looks += n_looks
            screened += n_screened
            described += n_used
        n = max(len(table), 1)
        rows.append({"skip_margin": skip, "screen_margin": screen, "accuracy": right / n, "splits_per_frame": split / n,
                     "looks_per_frame": looks / n, "screened_share": screened / max(described, 1)})  # fmt: skip
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, type=Path, help="image folder with rock/ paper/ scissors/ none/")
    ap.add_argument("--model", type=Path, default=None, help="model file (default: the one shipped)")
    ap.add_argument("--every", type=int, default=1, help="use every n-th image (default: all)")
    args = ap.parse_args(argv)
    if args.every < 1:
        ap.error("--every must be >= 1")
    try:
        items = list_images(args.data)[:: args.every]
        clf = GestureClassifier(args.model)
        table = []
        for k, (path, label) in enumerate(items):
            try:
                table.append(frame_scores(clf, fit_to_camera(read_rgb(path)), label))
            except DatasetError as exc:
                print(f"skipped: {exc}", file=sys.stderr)
            if (k + 1) % 500 == 0:
                print(f"scored {k + 1} / {len(items)} images", file=sys.stderr)
    except (DatasetError, ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    skips = sorted({0.4, 0.6, 0.8, 1.0, clf_module.SPLIT_SKIP_MARGIN})
    screens = sorted({-2.0, -1.5, -1.2, -1.0, -0.8, -0.6, clf_module.SHAPE_SCREEN_MARGIN})
    print(f"{len(table)} frames; shipped: skip margin {clf_module.SPLIT_SKIP_MARGIN}, "
          f"screen margin {clf_module.SHAPE_SCREEN_MARGIN}, min margin {clf.min_margin}")  # fmt: skip
    print(f"{'skip':>6} {'screen':>7} {'accuracy':>9} {'looks':>6} {'splits':>7} {'screened':>9}  (per frame)")
    for r in sweep(clf, table, skips, screens):
        print(f"{r['skip_margin']:>6} {r['screen_margin']:>7} {r['accuracy']:>9.4f} {r['looks_per_frame']:>6.2f} "
              f"{r['splits_per_frame']:>7.2f} {r['screened_share']:>9.1%}")  # fmt: skip
    print(f"(last row: every candidate scored and described; '{NONE}' when no margin beats {clf.min_margin})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
