"""Gesture recognition: how much of the error is the regions, the reading, or the choice.

    .venv/bin/python bench/look_bounds.py [--n 2000] [--seed 2] [--data DIR] [--every K]
                                          [--figure PNG] [--json]

Every look of every frame is made and each candidate scored as the classifier scores it; with
the true hand's mask (the renderer's, or ``DIR/masks/<class>/<stem>.png`` from
``rps-render-hands --masks``) each misread frame is put down to one cause
(``bench/looks/bounds.py``): no candidate holds the hand (IoU under 0.5), candidates hold it
but none reads its class, one reads it right but another answer is chosen, or a hand is read
where there is none.  Prints the accuracy, the two upper bounds (every hand a candidate holds
read right; every hand a candidate reads right chosen) and the misread frames by cause.  A
change of the classifier's choice can reach the second bound at most, a change of the features
or ELMs the first; only other regions go beyond it.  ``--figure`` draws the three and the causes.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from frames import add_frame_source_args  # noqa: E402
from looks.bounds import bound_of, summarise  # noqa: E402
from rps_perception.classifier import NONE, GestureClassifier, limit_blas_threads  # noqa: E402
from rps_perception.dataset import DatasetError, fit_to_camera, list_images, read_hand_mask, read_rgb  # noqa: E402
from rps_tutor_sim.hand_renderer import CLASSES, render_scene, scene_rng  # noqa: E402
from tqdm import tqdm  # noqa: E402


def frames_with_masks(args):
    """(rgb, truth, hand mask or None) of the frames to read: rendered, or from ``--data``."""
    if args.data is None:
        for i in range(0, args.n, args.every):
            s = render_scene(CLASSES[i % 4], scene_rng(args.seed, i))
            yield s.image, s.label, s.hand_mask
        return
    for path, label in list_images(args.data)[:: args.every]:
        hand = read_hand_mask(path, label)
        if label != NONE and hand is None:
            raise DatasetError(f"{path}: no hand mask at DIR/masks/{label}/{path.stem}.png "
                               "(rps-render-hands --masks writes them)")  # fmt: skip
        yield fit_to_camera(read_rgb(path)), label, hand


def figure(b, path: Path, target: float = 0.98) -> None:
    """The accuracy and its two bounds against the target, and the misread frames by cause."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, c) = plt.subplots(1, 2, figsize=(9.0, 2.8), dpi=120, gridspec_kw={"width_ratios": [1, 1.3]})
    names = ["as read now", "every hand a candidate\nreads right chosen", "every hand a candidate\nholds read right"]
    values = [100 * b.accuracy, 100 * b.read, 100 * b.found]
    a.barh(range(3), values, color=["C0", "C1", "C2"])
    a.axvline(100 * target, color="k", ls="--", lw=0.8, label=f"target {100 * target:g} %")
    a.set_yticks(range(3), names, fontsize=8)
    a.invert_yaxis()
    a.set_xlim(min(values + [100 * target]) - 1.5, 100)
    a.set_xlabel("frame accuracy (%)")
    a.legend(fontsize=7, loc="upper right")
    causes = list(b.causes)
    c.barh(range(len(causes)), [b.causes[k] for k in causes], color="C3")
    c.set_yticks(range(len(causes)), causes, fontsize=8)
    c.invert_yaxis()
    c.set_xlabel(f"misread frames of {b.frames}")
    fig.suptitle("What limits the answers: the regions, the reading, the choice", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_frame_source_args(ap, "an image folder with hand masks instead")
    ap.add_argument("--figure", type=Path, default=None, help="PNG of the accuracy, its bounds and the causes")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args()
    if args.n < 1 or args.every < 1:
        ap.error("--n and --every must be at least 1")
    clf = GestureClassifier()
    try:
        with limit_blas_threads():
            total = len(range(0, args.n, args.every)) if args.data is None else None
            bounds = [bound_of(clf, rgb, truth, hand)
                      for rgb, truth, hand in tqdm(frames_with_masks(args), total=total, desc="frames",
                                                   disable=args.json)]  # fmt: skip
    except DatasetError as e:
        print(f"look_bounds: {e}", file=sys.stderr)
        return 2
    b = summarise(bounds)
    if args.figure:
        figure(b, args.figure)
    if args.json:
        print(json.dumps(b.__dict__))
        return 0
    print(f"{b.frames} frames")
    print(f"accuracy as read now                                     {b.accuracy:.4f}")
    print(f"bound: every hand a candidate holds read right           {b.found:.4f}")
    print(f"bound: every hand a candidate reads right chosen         {b.read:.4f}")
    print("misread frames by cause:")
    for cause, count in b.causes.items():
        print(f"  {cause:52s} {count:5d}")
    print("the look holding the best candidate of the hands found: "
          + ", ".join(f"{k} {v}" for k, v in b.best_looks.items()))  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
