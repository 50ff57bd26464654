"""``rps-eval-gestures``: accuracy of a gesture model on an image folder.

    rps-eval-gestures --data DIR [--front-end landmarks|skin] [--model MODEL] [--min-margin M]
                      [--no-retry] [--no-segments] [--no-dark-look] [--no-balance-look]
                      [--relook-margin R] [--part-relook-margin P]
                      [--hands-only] [--against MODEL] [--json] [--errors PNG]

``--front-end`` picks the reader: ``landmarks`` (the default, as for a real camera: each image
read as a photo on its own) or ``skin`` (the paper's skin filter + ELM, the simulated session's);
the options about looks and margins of the skin filter are the skin front end's only.

Images of any size and usual format are fitted to the camera's 320x240 without distortion.
Prints accuracy, per-class recall, the confusion matrix (rows true, columns predicted, in the
order rock, paper, scissors, none of the classes found) and ms per frame (filter + features +
ELM, image decoding excluded).  ``--errors PNG`` draws the misread images (up to 48) to one
contact sheet, each with its true and read class and the region the answer came from: the
quickest way to see why a model fails on your own photos.  ``--min-margin`` is the hand-over-none
margin a frame must beat to show a hand (the gesture node's ``min_margin``): lower finds more
hands and calls more empty frames hands.  ``--no-retry`` gives one look per frame (the node's
``retry_skin_boxes:=false segment_look:=false dark_look:=false balance_look:=false``);
``--no-segments`` keeps the
retry boxes but not the look that cuts the skin mask along colour edges (``segment_look:=false``);
``--no-dark-look`` leaves out the look at a dark frame brightened (``dark_look:=false``),
``--no-balance-look`` the last one, at a frame with a colour cast white-balanced
(``balance_look:=false``);
``--relook-margin R`` looks again at hands found by a margin under R
and takes the clearest (the node's ``relook_margin``: more accurate, slower);
``--part-relook-margin P`` does so for hands that are a colour-split part of a region, found by a
margin under P (the node's ``part_relook_margin``; 0: never).  ``--hands-only``,
for a folder without none/ (photos that all show a move), reads each image as its clearest hand
(a forced choice among the hand classes) instead of allowing "none": the accuracy of the gesture
given that a hand is shown.  ``--against MODEL`` (a file, or ``shipped``) reads every image with a
second model under the same settings, prints its accuracy too, and the images only one of the two
reads right, with McNemar's exact p-value of that split: whether a model trained on your photos
(``scripts/train_with_my_photos.sh``) reads them better than the shipped one, or by chance.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from rps_common import cli
from rps_perception.classifier import (
    MIN_MARGIN,
    NONE,
    PART_RELOOK_MARGIN,
    RELOOK_MARGIN,
    RETRY_SKIN_FILTERS,
    GestureClassifier,
    limit_blas_threads,
)
from rps_perception.dataset import CLASSES, DatasetError, fit_to_camera, list_images, read_rgb
from rps_perception.elm import ModelFileError
from rps_perception.landmark_classifier import MIN_MARGIN as LANDMARK_MIN_MARGIN
from rps_perception.landmark_classifier import LandmarkClassifier
from rps_perception.landmark_models import LandmarkModelError
from rps_perception.paired import paired_p_value
from rps_perception.train_elm import format_confusion

MAX_ERRORS_SHOWN = 48  # misread images on the --errors sheet (8 columns)


def evaluate_folder(clf: GestureClassifier, data: Path, errors: list | None = None, hands_only: bool = False,
                    against: GestureClassifier | None = None) -> dict:  # fmt: skip
    """Classify every image of ``data``; the dict printed by ``--json``.  Misread frames are
    appended to ``errors`` as (frame, true class, GestureResult) when it is given.  With
    ``hands_only`` every image must show a hand, and is read as its clearest hand
    (:meth:`GestureClassifier.classify_hand`).  With ``against``, every image is read by that
    classifier too, and ``"against"`` holds its own result and the paired comparison: the images
    only ``clf`` reads right (``gains``), those only ``against`` does (``losses``), and McNemar's
    exact p-value of that split (:mod:`rps_perception.paired`)."""
    items = list_images(data)
    classes = [c for c in CLASSES if any(lab == c for _, lab in items)]
    if hands_only and NONE in classes:
        raise DatasetError(f"{data}: --hands-only is for images that all show a hand, and {NONE}/ has some")
    readers = [clf] if against is None else [clf, against]
    tallies = [_Tally(len(classes)) for _ in readers]
    unreadable: list[str] = []
    gains = losses = 0
    for path, label in items:
        try:
            frame = fit_to_camera(read_rgb(path))
        except DatasetError as exc:
            unreadable.append(str(exc))
            continue
        right = []
        for reader, tally in zip(readers, tallies, strict=True):
            t0 = time.perf_counter()
            result = reader.classify_hand(frame) if hands_only else reader.classify(frame)
            tally.spent += time.perf_counter() - t0
            tally.conf[classes.index(label), CLASSES.index(result.label)] += 1
            right.append(result.label == label)
            if reader is clf and errors is not None and not right[0] and len(errors) < MAX_ERRORS_SHOWN:
                errors.append((frame, label, result))
        if against is not None:
            gains += right[0] and not right[1]
            losses += right[1] and not right[0]
    out = tallies[0].summary(classes) | {"unreadable": len(unreadable), "unreadable_files": unreadable,
                                         "hands_only": hands_only}  # fmt: skip
    if against is not None:
        out["against"] = tallies[1].summary(classes) | {
            "gains": gains, "losses": losses, "p_value": paired_p_value(gains, losses)}  # fmt: skip
    return out


class _Tally:
    """One reader's confusion counts (rows: the folder's classes; columns: all of CLASSES) and time."""

    def __init__(self, n_classes: int) -> None:
        self.conf = np.zeros((n_classes, len(CLASSES)), np.int64)
        self.spent = 0.0

    def summary(self, classes: list[str]) -> dict:
        conf = self.conf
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
            "ms_per_frame": self.spent * 1000.0 / max(n, 1),
        }


def error_sheet(errors: list, path: Path, columns: int = 8) -> Path:
    """Draw misread frames to one PNG: true -> read class, margin, and the chosen region's box."""
    import cv2

    from rps_perception.overlay import annotated, caption

    tiles = [annotated(frame, result, caption(result, label)) for frame, label, result in errors]
    if not tiles:
        tiles = [np.zeros((240, 320, 3), np.uint8)]
        cv2.putText(tiles[0], "no misread images", (60, 125), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 1)
    while len(tiles) % columns and len(tiles) > columns:
        tiles.append(np.zeros_like(tiles[0]))
    rows = [np.concatenate(tiles[i : i + columns], axis=1) for i in range(0, len(tiles), columns)]
    sheet = np.concatenate(rows, axis=0)
    if not cv2.imwrite(str(path), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR)):
        raise OSError(f"{path}: could not write the PNG")
    return path


def main(argv: list[str] | None = None) -> int:
    ap = cli.Parser(prog="rps-eval-gestures", description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, type=cli.existing, help="image folder with rock/ paper/ scissors/ none/")
    ap.add_argument("--front-end", choices=("landmarks", "skin"), default="landmarks",
                    help="landmarks: hand landmarks + ELM (default); skin: skin-colour filter + ELM")  # fmt: skip
    ap.add_argument("--model", type=cli.existing, default=None,
                    help="model file of the front end (default: the one shipped)")  # fmt: skip
    ap.add_argument("--min-margin", type=cli.number(-100, 100), default=None,
                    help=f"margin a frame's best class must beat to show a hand (default: skin {MIN_MARGIN}, "
                         f"landmarks {LANDMARK_MIN_MARGIN})")  # fmt: skip
    ap.add_argument("--no-retry", action="store_true",
                    help="one look per frame, none through the retry skin boxes (faster, less accurate)")  # fmt: skip
    ap.add_argument("--no-segments", action="store_true",
                    help="no look cutting the skin mask along colour edges (faster, less accurate)")  # fmt: skip
    ap.add_argument("--no-dark-look", action="store_true",
                    help="no look at a dark frame brightened (faster; misses hands in dim light)")
    ap.add_argument("--no-balance-look", action="store_true",
                    help="no last look at a frame with a colour cast white-balanced (faster; misses hands under"
                         " tinted light)")  # fmt: skip
    ap.add_argument("--relook-margin", type=cli.number(-100, 100), default=RELOOK_MARGIN,
                    help="look again through the retry boxes at hands found by a margin under this and take "
                         f"the clearest (default {RELOOK_MARGIN}: never)")  # fmt: skip
    ap.add_argument("--part-relook-margin", type=cli.number(-100, 100), default=PART_RELOOK_MARGIN,
                    help="look again at hands that are a colour-split part of a region, found by a margin under "
                         f"this, and take the clearest (default {PART_RELOOK_MARGIN}; 0: never)")  # fmt: skip
    ap.add_argument("--hands-only", action="store_true",
                    help="every image shows a hand (no none/ folder): read each as its clearest hand, never none")
    ap.add_argument("--against", default=None, metavar="MODEL",
                    help="read every image with this model too (a file, or 'shipped'), same settings, and say "
                         "which reads more right and whether the difference is more than chance")  # fmt: skip
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    ap.add_argument("--errors", type=cli.out_file, default=None, help=f"PNG of up to {MAX_ERRORS_SHOWN} misread images")
    args = ap.parse_args(argv)
    skin_only = [flag for flag, given in (("--no-retry", args.no_retry), ("--no-segments", args.no_segments),
                 ("--no-dark-look", args.no_dark_look), ("--no-balance-look", args.no_balance_look),
                 ("--relook-margin", args.relook_margin != RELOOK_MARGIN),
                 ("--part-relook-margin", args.part_relook_margin != PART_RELOOK_MARGIN)) if given]  # fmt: skip
    if args.front_end == "landmarks" and skin_only:
        ap.error(f"{', '.join(skin_only)}: options of the skin front end (add --front-end skin)")
    errors: list | None = [] if args.errors else None
    try:
        if args.front_end == "landmarks":
            margin = LANDMARK_MIN_MARGIN if args.min_margin is None else args.min_margin
            make = lambda model: LandmarkClassifier(model, min_margin=margin)
        else:
            retries = () if args.no_retry else RETRY_SKIN_FILTERS
            settings = dict(min_margin=MIN_MARGIN if args.min_margin is None else args.min_margin,
                            retry_skins=retries, relook_margin=args.relook_margin,
                            segments=not (args.no_retry or args.no_segments),
                            part_relook_margin=args.part_relook_margin,
                            dark_look=not (args.no_retry or args.no_dark_look),
                            balance_look=not (args.no_retry or args.no_balance_look))  # fmt: skip
            make = lambda model: GestureClassifier(model, **settings)
        clf = make(args.model)
        against = None
        if args.against is not None:
            against = make(None if args.against == "shipped" else Path(args.against))
        with limit_blas_threads():  # as the gesture node runs (classifier.FRAME_BLAS_THREADS)
            result = evaluate_folder(clf, args.data, errors, args.hands_only, against)
        result["front_end"] = args.front_end
        if args.errors:
            error_sheet(errors, args.errors)
    except (DatasetError, ModelFileError, LandmarkModelError, OSError) as exc:
        print(f"rps-eval-gestures: {exc}", file=sys.stderr)
        return 2
    for problem in result["unreadable_files"]:  # left out of the score, and said so
        print(f"rps-eval-gestures: left out {problem}", file=sys.stderr)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"accuracy {result['accuracy']:.4f} on {result['n']} images, {result['ms_per_frame']:.2f} ms per frame")
        print("per class: " + ", ".join(f"{k} {v:.3f}" for k, v in result["per_class"].items()))
        print(format_confusion(result))
        if against is not None:
            print(against_line(result["against"], args.against))
    return 0


def against_line(other: dict, name: str) -> str:
    """The paired comparison with ``--against``'s model, in words."""
    p = other["p_value"]
    verdict = ("more than chance (p < 0.05)" if p < 0.05 else "no more than chance would often give")
    return (f"against {name}: accuracy {other['accuracy']:.4f}; {other['gains']} images only this model reads "
            f"right, {other['losses']} only that one: McNemar p = {p:.3f}, {verdict}")  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
