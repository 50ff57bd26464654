"""``rps-train-elm``: train the gesture ELM from an image folder.

``--front-end landmarks`` trains the landmark front end's ELM instead
(:mod:`rps_perception.landmark_training`); the rest of this text is the skin front end's.

    rps-train-elm --data DIR [--data DIR2 ...] [--weights 1,10] --out MODEL [--groups shape+hog+inner]
                  [--hidden 2500,2500,2500] [--components 0,64,64] [--alpha 1e-2] [--balance 0.7]
                  [--separate-outputs] [--seed 0] [--holdout 0.2] [--cache FEATURES.npz]

Holds out a stratified share of the images, trains on the rest, prints the held-out accuracy
and confusion matrix (also drawn to ``MODEL`` with suffix ``.confusion.png``), and saves the
model.  Several ``--data`` folders are trained on together (for example rendered frames and
photos of your own hand), each held out from separately and its held-out accuracy printed;
``--weights`` makes each example of a folder count that many times (whether a few photos beside
many rendered frames gain from a weight is for their own held-out figure to say).
``--refit-all`` then retrains on every image before saving.  ``--cache FILE`` keeps the extracted
candidates and features in FILE and takes those of unchanged images from it on the next run
(trying other ``--hidden``, ``--alpha`` or ``--balance`` on the same images skips the extraction,
most of a retrain's time); it is rebuilt when the feature code changes.  The model is a committee of ELMs on
feature groups (``--groups shape+hog+inner``, the default: one ELM on the shape measures, one on
the HOG of the whole crop, one on the HOG of its inner patch; ``shape+hog``: the first two) or one
ELM on every feature (``--groups all``); ``--hidden`` and ``--components`` give one value per group.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from rps_common import cli
from rps_perception import feature_cache, training
from rps_perception.classifier import GestureClassifier
from rps_perception.committee import MemberSpec
from rps_perception.dataset import DatasetError, list_images


def confusion_png(result: dict, path: Path, title: str) -> Path:
    """Draw a confusion matrix (counts and row shares) to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    conf = np.array(result["confusion"], dtype=float)
    share = conf / np.maximum(conf.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(4.8, 4.2), dpi=120)
    ax.imshow(share, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(conf.shape[1]), result["predicted_classes"])
    ax.set_yticks(range(conf.shape[0]), result["classes"])
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    for i in range(conf.shape[0]):
        for j in range(conf.shape[1]):
            ax.text(
                j, i, f"{int(conf[i, j])}", ha="center", va="center", color="white" if share[i, j] > 0.5 else "black"
            )
    ax.set_title(f"{title}\naccuracy {result['accuracy']:.3f} (n = {result['n']})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def format_confusion(result: dict) -> str:
    """The confusion matrix as aligned text."""
    cols = result["predicted_classes"]
    lines = ["true \\ predicted  " + " ".join(f"{c:>9s}" for c in cols)]
    for cls, row in zip(result["classes"], result["confusion"], strict=True):
        lines.append(f"{cls:>17s}  " + " ".join(f"{v:9d}" for v in row))
    return "\n".join(lines)


def _members(specs: tuple[MemberSpec, ...], hidden: str | None, components: str | None) -> list[MemberSpec]:
    """The groups' specs with ``--hidden`` / ``--components`` (comma lists, one value per group) applied."""
    out = list(specs)
    for flag, text, field in (("--hidden", hidden, "n_hidden"), ("--components", components, "n_components")):
        if text is None:
            continue
        try:
            values = [int(v) for v in text.split(",")]
        except ValueError:
            raise ValueError(f"{flag} {text!r}: give whole numbers separated by commas") from None
        if len(values) != len(out) or any(v < (1 if field == "n_hidden" else 0) for v in values):
            names = ",".join(s.name for s in out)
            raise ValueError(f"{flag} {text!r}: one value per group ({names}), hidden >= 1, components >= 0")
        if field == "n_components":
            values = [v or None for v in values]
        out = [replace(s, **{field: v}) for s, v in zip(out, values, strict=True)]
    return out


def _defaults(field: str) -> str:
    """The default of ``--hidden`` / ``--components`` for each choice of ``--groups``, as help text."""
    return ", ".join(
        f"{','.join(str(getattr(s, field) or 0) for s in specs)} for {name}" for name, specs in training.GROUPS.items()
    )


def _folder_weights(text: str | None, n_folders: int) -> list[float]:
    """``--weights`` as one weight per --data folder (all 1 without it)."""
    if text is None:
        return [1.0] * n_folders
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != n_folders or not all(np.isfinite(v) and v > 0 for v in values):
        raise ValueError(f"--weights {text!r}: one number > 0 per --data folder ({n_folders})")
    return values


def main(argv: list[str] | None = None) -> int:
    front = cli.Parser(add_help=False)
    front.add_argument("--front-end", choices=("skin", "landmarks"), default="skin")
    chosen, rest = front.parse_known_args(sys.argv[1:] if argv is None else argv)
    if chosen.front_end == "landmarks":
        from rps_perception import landmark_training

        return landmark_training.main(rest)
    return train_skin(rest)


def train_skin(argv: list[str]) -> int:
    """The skin front end's training (the paper's section II.D)."""
    ap = cli.Parser(prog="rps-train-elm", description=__doc__.split("\n")[0])
    ap.add_argument("--front-end", choices=("skin", "landmarks"), default="skin",
                    help="skin: the skin filter + ELM committee (this help); landmarks: hand landmarks + ELM "
                         "(rps-train-elm --front-end landmarks --help)")  # fmt: skip
    ap.add_argument("--data", required=True, type=cli.existing, action="append",
                    help="image folder with rock/ paper/ scissors/ none/ (repeat it to train on several)")
    ap.add_argument("--weights", default=None,
                    help="how much each --data folder's examples count, comma-separated, > 0 (default all 1)")
    ap.add_argument("--out", required=True, type=cli.out_file, help="model file to write (.npz)")
    ap.add_argument("--groups", choices=sorted(training.GROUPS), default=training.DEFAULT_GROUPS,
                    help=f"feature groups, one ELM each (default {training.DEFAULT_GROUPS}; all: one ELM on all)")
    ap.add_argument("--hidden", default=None,
                    help=f"hidden units per group, comma-separated (default {_defaults('n_hidden')})")  # fmt: skip
    ap.add_argument("--components", default=None, help="principal axes each group's inputs are projected onto, "
                    f"comma-separated, 0 = no projection (default {_defaults('n_components')})")  # fmt: skip
    ap.add_argument("--alpha", type=cli.number(0, 1e6, lo_open=True), default=training.ALPHA,
                    help=f"ridge penalty (default {training.ALPHA})")  # fmt: skip
    ap.add_argument("--balance", type=cli.number(0, 1), default=training.CLASS_BALANCE,
                    help=f"class weights (1 / frequency) ** this (default {training.CLASS_BALANCE}; 0 = none)")
    ap.add_argument("--none-share", type=cli.number(0, 1, lo_open=True), default=training.NONE_SHARE,
                    help=f"share of the 'none' examples each fit sees, at least {training.MIN_NONE_ROWS} "
                         f"(default {training.NONE_SHARE}; 1: all)")  # fmt: skip
    ap.add_argument("--separate-outputs", action="store_true",
                    help="the committee's scores as the mean of its members' own (no joint output layer)")
    ap.add_argument("--seed", type=cli.integer(0, 2**31 - 1), default=0, help="seed of the hidden layer and the split")
    ap.add_argument("--holdout", type=cli.number(0, 0.9), default=0.2,
                    help="share held out for the accuracy (default 0.2)")  # fmt: skip
    ap.add_argument("--workers", type=cli.integer(0, 1024), default=0,
                    help="processes for feature extraction (default: all cores)")  # fmt: skip
    ap.add_argument("--refit-all", action="store_true", help="after measuring, retrain on every image")
    ap.add_argument("--cache", type=cli.out_file, default=None,
                    help="file (.npz) to keep the extracted features in and reuse for unchanged images")  # fmt: skip
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    try:
        members = _members(training.GROUPS[args.groups], args.hidden, args.components)
    except ValueError as exc:
        ap.error(str(exc))
    try:
        weights = _folder_weights(args.weights, len(args.data))
    except ValueError as exc:
        ap.error(str(exc))
    t0 = time.perf_counter()
    try:
        folders = [list_images(d) for d in args.data]
    except DatasetError as exc:
        print(f"rps-train-elm: {exc}", file=sys.stderr)
        return 2
    items = [it for folder in folders for it in folder]
    if len({str(p) for p, _ in items}) < len(items):
        ap.error("an image is in more than one --data folder")
    bar = tqdm(total=len(items), unit="img", desc="features", disable=args.quiet)
    try:
        samples, cached = feature_cache.extract(items, args.cache, args.workers, bar.update)
    except DatasetError as exc:  # an image that cannot be read: named, no model written
        bar.close()
        print(f"rps-train-elm: {exc}; remove or replace it and train again", file=sys.stderr)
        return 2
    bar.close()
    if args.cache is not None:
        print(f"features: {cached} images from {args.cache}, {len(items) - cached} extracted")
    weight_of = {str(p): w for folder, w in zip(folders, weights, strict=True) for p, _ in folder}
    samples = [replace(s, weight=weight_of[s.path]) for s in samples]
    by_path = {s.path: s for s in samples}
    train, test, tests = [], [], []  # tests: each folder's held-out samples
    for folder in folders:  # each folder split on its own, so that each has its held-out share
        train_items, test_items = training.split(folder, args.holdout, args.seed)
        train += [by_path[str(p)] for p, _ in train_items]
        tests.append([by_path[str(p)] for p, _ in test_items])
        test += tests[-1]
    joint = not args.separate_outputs
    try:
        model = training.fit(train, members, args.alpha, args.seed, balance=args.balance, joint=joint,
                             none_share=args.none_share)
    except ValueError as exc:
        print(f"rps-train-elm: {exc}", file=sys.stderr)
        return 2
    fit_s = time.perf_counter() - t0
    report: dict = {"images": len(items), "train": len(train), "held_out": len(test), "train_s": round(fit_s, 2)}
    if test:
        clf = GestureClassifier(model)
        result = training.evaluate(clf, test)
        report.update(accuracy=result["accuracy"], per_class=result["per_class"])
        print(f"held-out accuracy {result['accuracy']:.4f} on {len(test)} images")
        print(format_confusion(result))
        names = ", ".join(d.name for d in args.data)
        png = confusion_png(result, args.out.with_suffix(".confusion.png"), f"held-out, {names}")
        print(f"confusion matrix: {png}")
        if len(folders) > 1:
            report["per_folder"] = {}
            for d, held in zip(args.data, tests, strict=True):
                if held:
                    own = training.evaluate(clf, held)
                    report["per_folder"][str(d)] = {"accuracy": own["accuracy"], "n": own["n"]}
                    print(f"  {d}: held-out accuracy {own['accuracy']:.4f} on {own['n']} images")
    if args.refit_all:
        model = training.fit(samples, members, args.alpha, args.seed, balance=args.balance, joint=joint,
                             none_share=args.none_share)
    model.meta.update(data=[str(d) for d in args.data], weights=weights, report=report)
    model.save(args.out)
    print(json.dumps(report))
    print(f"model: {args.out} (trained in {fit_s:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
