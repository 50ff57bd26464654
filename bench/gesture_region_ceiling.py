"""How far better hand regions could take the gesture classifier: each hand frame of a masked
folder read from its true hand region alone.

    .venv/bin/python bench/gesture_region_ceiling.py --data DIR [--every K]

DIR needs hand masks (``rps-render-hands --masks``).  For every hand frame (every K-th) it prints
how often the shipped classifier reads the move right:
- as shipped (``classify``: its own skin regions, looks and decision);
- from the hand mask as the frame's only region (perfect segmentation);
- from the pixels of the mask that the default skin box takes, and that the wide retry box takes
  (segmentation that separates the hand from every other skin-coloured thing, but keeps the
  filter's own misses inside the hand).
Each region is described and decided as ``classify`` would (other palm included); "forced" reads a
region called none as its best hand class, since the region is known to be the hand.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np
from rps_common.gesture_data import mask_path
from rps_perception.classifier import (
    NONE,
    FrameRegions,
    GestureClassifier,
    described_candidates,
    half_frame,
    region_candidate_list,
    with_other_palms,
)
from rps_perception.dataset import fit_to_camera, list_images, read_rgb
from rps_perception.hand_finder import skin_regions
from rps_perception.skin_filter import DEFAULT_SKIN_FILTER, WIDE_SKIN_FILTER, filtered_mask

WAYS = ("true mask", "mask within the default box", "mask within the wide box")


def read_region(clf: GestureClassifier, small: np.ndarray, region: np.ndarray) -> tuple[str, str]:
    """(answer, forced answer) for the half-resolution frame ``small`` with ``region`` its only region."""
    frame = FrameRegions(small, skin_regions(region, 1, 1), 1)
    cands = region_candidate_list(frame)
    if not cands:
        return NONE, NONE
    rows, alt_of = with_other_palms(cands)
    label, _, _, best = clf.decide(described_candidates(rows, frame)[1].astype(np.float32), alt_of)
    if label != NONE or best is None:
        return label, label
    hands = {c: v for c, v in zip(clf.model.classes_.tolist(), best, strict=True) if c != NONE}
    return label, max(hands, key=hands.get)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, type=Path, help="image folder with hand masks")
    ap.add_argument("--every", type=int, default=1, help="take every K-th image")
    args = ap.parse_args(argv)
    clf = GestureClassifier()
    items = list_images(args.data)[:: max(args.every, 1)]
    items = [(p, c) for p, c in items if c != NONE and mask_path(p, c).is_file()]
    if not items:
        print(f"{args.data}: no hand images with masks", file=sys.stderr)
        return 2
    right = np.zeros(1 + 2 * len(WAYS), int)  # as shipped, then (answer, forced) for each way
    for path, label in items:
        rgb = fit_to_camera(read_rgb(path))
        right[0] += clf.classify(rgb).label == label
        small = half_frame(rgb)
        hand = fit_to_camera(np.ascontiguousarray(read_rgb(mask_path(path, label))[:, :, 0]))
        hand = cv2.resize(hand, (small.shape[1], small.shape[0]), interpolation=cv2.INTER_AREA) > 127
        regions = (hand, hand & (filtered_mask(small, DEFAULT_SKIN_FILTER) > 0),
                   hand & (filtered_mask(small, WIDE_SKIN_FILTER) > 0))  # fmt: skip
        for k, region in enumerate(regions):
            answers = read_region(clf, small, region.astype(np.uint8))
            right[1 + 2 * k] += answers[0] == label
            right[2 + 2 * k] += answers[1] == label
    n = len(items)
    print(f"{n} hand frames of {args.data}: as shipped {right[0] / n:.4f}")
    for k, way in enumerate(WAYS):
        print(f"  from the {way} alone: {right[1 + 2 * k] / n:.4f} (forced to a hand class {right[2 + 2 * k] / n:.4f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
