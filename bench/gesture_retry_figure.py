"""Draw docs/figures/gesture_retries.png: rendered frames in which the skin filter's box finds no
hand and a retry box does (classifier.RETRY_SKIN_FILTERS).

    .venv/bin/python bench/gesture_retry_figure.py [--seed 2] [--n 6] [--out PNG]

Each row: the frame with the hand found and its class; the default box's skin mask; the mask
of the retry box that found the hand. Frames are rendered afresh (seeded), nothing is read.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np
from rps_perception.skin_filter import WIDE_SKIN_FILTER, filtered_mask
from rps_tutor_sim.hand_renderer import CLASSES, render_scene, scene_rng

from rps_perception import classifier as C

ROOT = Path(__file__).resolve().parents[1]


def _label(img: np.ndarray, text: str) -> np.ndarray:
    out = img.copy()
    cv2.rectangle(out, (0, 0), (out.shape[1] - 1, 17), (0, 0, 0), -1)
    cv2.putText(out, text, (3, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def _mask_tile(rgb: np.ndarray, box) -> np.ndarray:
    mask = filtered_mask(C.half_frame(rgb), box)
    big = cv2.resize(mask, (rgb.shape[1], rgb.shape[0]), interpolation=cv2.INTER_NEAREST) > 0
    tile = (rgb * 0.35).astype(np.uint8)
    tile[big] = (255, 80, 80)
    return tile


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--n", type=int, default=6, help="rows (frames rescued by a retry)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "gesture_retries.png")
    args = ap.parse_args(argv)
    one_look = C.GestureClassifier(retry_skins=(), dark_look=False, balance_look=False)
    clf = C.GestureClassifier()
    rows, found = [], {"wide": 0, "narrow": 0}
    for i in range(4000):
        if len(rows) >= args.n:
            break
        scene = render_scene(CLASSES[i % len(CLASSES)], scene_rng(args.seed, i))
        if scene.label == "none" or one_look.classify(scene.image).label != "none":
            continue
        result = clf.classify(scene.image)
        if result.label != scene.label:
            continue
        # which retry box found it: the first whose look alone gives this answer
        for box in clf.retry_skins:
            alone = C.GestureClassifier(clf.model, skin=box, retry_skins=(), dark_look=False,
                                        balance_look=False).classify(scene.image)  # fmt: skip
            if alone.label == result.label and alone.margin > clf.retry_margin:
                break
        kind = "wide" if box == WIDE_SKIN_FILTER else "narrow"
        if found[kind] >= (args.n + 1) // 2:
            continue  # both kinds of rescue in the figure
        found[kind] += 1
        shown = scene.image.copy()
        x, y, w, h = result.box
        cv2.rectangle(shown, (x, y), (x + w - 1, y + h - 1), (255, 255, 0), 2)
        rows.append(np.concatenate([
            _label(shown, f"frame {i}: {scene.label}, read {result.label} ({result.margin:+.2f})"),
            _label(_mask_tile(scene.image, C.DEFAULT_SKIN_FILTER), "default box: no hand"),
            _label(_mask_tile(scene.image, box), f"{kind} box: the hand"),
        ], axis=1))  # fmt: skip
        print(f"frame {i}: {scene.label} found through the {kind} box", file=sys.stderr)
    if not rows:
        print("no frame was rescued by a retry", file=sys.stderr)
        return 1
    sheet = np.concatenate(rows, axis=0)
    if not cv2.imwrite(str(args.out), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR)):
        print(f"could not write {args.out}", file=sys.stderr)
        return 2
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
