"""``rps-eval-gestures``: accuracy of a gesture model on an image folder.

    rps-eval-gestures --data DIR [--model MODEL] [--json]

Images of any size and usual format are fitted to the camera's 320x240 without distortion.
Prints accuracy, per-class recall, the confusion matrix (rows true, columns predicted, in the
order rock, paper, scissors, none of the classes found) and ms per frame (filter + features +
ELM, image decoding excluded).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from rps_perception.classifier import GestureClassifier
from rps_perception.dataset import CLASSES, DatasetError, fit_to_camera, list_images, read_rgb
from rps_perception.elm import ModelFileError
from rps_perception.train_elm import format_confusion


def evaluate_folder(clf: GestureClassifier, data: Path) -> dict:
    """Classify every image of ``data``; the dict printed by ``--json``."""
    items = list_images(data)
    classes = [c for c in CLASSES if any(lab == c for _, lab in items)]
    conf = np.zeros((len(classes), len(CLASSES)), np.int64)
    spent = 0.0
    unreadable = 0
    for path, label in items:
        try:
            frame = fit_to_camera(read_rgb(path))
        except DatasetError:
            unreadable += 1
            continue
        t0 = time.perf_counter()
        pred = clf.classify(frame).label
        spent += time.perf_counter() - t0
        conf[classes.index(label), CLASSES.index(pred)] += 1
    cols = classes + [c for c in CLASSES if c not in classes and conf[:, CLASSES.index(c)].any()]
    conf = conf[:, [CLASSES.index(c) for c in cols]]
    n = int(conf.sum())
    return {
        "accuracy": float(sum(conf[i, cols.index(c)] for i, c in enumerate(classes)) / max(n, 1)),
        "per_class": {c: float(conf[i, cols.index(c)] / max(conf[i].sum(), 1)) for i, c in enumerate(classes)},
        "confusion": conf.tolist(),
        "classes": classes,
        "predicted_classes": cols,
        "n": n,
        "unreadable": unreadable,
        "ms_per_frame": spent * 1000.0 / max(n, 1),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="rps-eval-gestures", description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, type=Path, help="image folder with rock/ paper/ scissors/ none/")
    ap.add_argument("--model", type=Path, default=None, help="model file (default: the one shipped)")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    args = ap.parse_args(argv)
    try:
        clf = GestureClassifier(args.model)
        result = evaluate_folder(clf, args.data)
    except (DatasetError, ModelFileError) as exc:
        print(f"rps-eval-gestures: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result))
    else:
        print(f"accuracy {result['accuracy']:.4f} on {result['n']} images, {result['ms_per_frame']:.2f} ms per frame")
        print("per class: " + ", ".join(f"{k} {v:.3f}" for k, v in result["per_class"].items()))
        print(format_confusion(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
