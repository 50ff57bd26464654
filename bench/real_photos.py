"""Real photographs at several distances, for any classifier settings side by side.

    .venv/bin/python bench/real_photos.py [--data DIR] [--scales 1,0.7,0.5,0.35] [--dimmer 1,0.6,0.35]
                                          [--casts neutral,cool,warm] [--quiet]
                                          [--setting NAME=KEY:VALUE,KEY:VALUE ...] [--mediapipe]

Every photo of ``DIR/<class>/`` (default: tests/data/real_photos, the eleven real photos we have)
is fitted to the camera's 320x240 and shrunk about its centre to each scale (a hand farther from
the camera, ``dataset.farther``), darkened by each ``--dimmer`` factor (dimmer light,
``dataset.dimmer``; default 1 alone) and given each ``--casts`` white balance (per-channel gains,
``dataset.CASTS`` and ``dataset.tinted``; default neutral alone), then classified by each
setting of the skin front end (GestureClassifier keyword arguments; ``default`` is always there);
``--landmarks`` adds the landmark front end, and ``--mediapipe`` the MediaPipe peer of
``frames.py`` (MediaPipe Hands with a finger rule, once bench/peers/setup_mediapipe.sh has been
run).  Every reader is scored against the folder's labels but for bench/frames.RELABELLED
(messi5.jpg, whose footballer's open hand is in view, counts as paper).  Prints, per reader,
the frames read right at each condition and every frame read wrong with its answer and margin.
The figures are in docs/perception.md.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

import numpy as np
from frames import RELABELLED, mediapipe_peer
from rps_perception.classifier import GestureClassifier, limit_blas_threads
from rps_perception.dataset import CASTS, dimmer, farther, fit_to_camera, list_images, read_rgb, tinted
from rps_perception.landmark_classifier import LandmarkClassifier

ROOT = Path(__file__).resolve().parents[1]
def parse_setting(text: str) -> tuple[str, dict]:
    """``name=key:value,key:value`` (values as Python literals) as (name, keyword arguments)."""
    name, _, spec = text.partition("=")
    kwargs = {}
    for item in filter(None, spec.split(",")):
        key, sep, value = item.partition(":")
        if not sep:
            raise ValueError(f"setting {text!r}: {item!r} is not key:value")
        kwargs[key] = ast.literal_eval(value)
    return name, kwargs


def report(name: str, frames: list[tuple], labels: list[str], notes: list[str], n_photos: int,
           conditions: list[str], extra: str = "", quiet: bool = False) -> None:  # fmt: skip
    """Print one setting's frames read right, in all and at each condition (its name: the scale,
    then the dimmer factor and the cast when not 1 and neutral), and each frame it read wrong
    (with its note, e.g. the margin)."""
    right = dict.fromkeys(conditions, 0)
    wrong = []
    for (path, label, s, _), got, note in zip(frames, labels, notes, strict=True):
        if got == label:
            right[s] += 1
        else:
            wrong.append(f"{label}/{path.name} at {s}: {got}{note}")
    per = "  ".join(f"{c}: {right[c]}/{n_photos}" for c in conditions)
    print(f"{name}: {sum(right.values())}/{len(frames)} right ({per}){extra}")
    for w in [] if quiet else wrong:
        print(f"    wrong: {w}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=ROOT / "tests" / "data" / "real_photos")
    ap.add_argument("--scales", default="1,0.7,0.5,0.35", help="comma-separated, each in (0, 1]")
    ap.add_argument("--dimmer", default="1", help="brightness factors, comma-separated, each in (0, 1]")
    ap.add_argument("--casts", default="neutral", help=f"white balances, comma-separated, of {', '.join(CASTS)}")
    ap.add_argument("--quiet", action="store_true", help="totals only, not every frame read wrong")
    ap.add_argument("--setting", action="append", default=[], help="NAME=KEY:VALUE,... (repeatable)")
    ap.add_argument("--mediapipe", action="store_true", help="MediaPipe Hands + finger rule on the same frames")
    ap.add_argument("--landmarks", action="store_true", help="the landmark front end on the same frames too")
    args = ap.parse_args(argv)
    scales = [float(s) for s in args.scales.split(",")]
    factors = [float(f) for f in args.dimmer.split(",")]
    casts = args.casts.split(",")
    unknown = [c for c in casts if c not in CASTS]
    if unknown:
        ap.error(f"--casts: unknown {', '.join(unknown)} (known: {', '.join(CASTS)})")
    settings = dict([("default", {})] + [parse_setting(s) for s in args.setting])
    photos = [(p, RELABELLED.get(p.name, label), fit_to_camera(read_rgb(p))) for p, label in list_images(args.data)]
    conditions = [(s, f, c, " ".join([str(s)] + ([f"x{f}"] if f != 1 else []) + ([c] if c != "neutral" else [])))
                  for c in casts for f in factors for s in scales]  # fmt: skip
    frames = [(path, label, name, tinted(dimmer(farther(rgb, s), f), CASTS[c]))
              for path, label, rgb in photos for s, f, c, name in conditions]  # fmt: skip
    print(f"{len(photos)} photos of {args.data}, scales {', '.join(map(str, scales))}"
          + ("" if factors == [1.0] else f", brightness x{', x'.join(map(str, factors))}")
          + ("" if casts == ["neutral"] else f", white balance {', '.join(casts)}"))
    names = [name for *_, name in conditions]
    with limit_blas_threads():
        for name, kwargs in settings.items():
            clf = GestureClassifier(**kwargs)
            got = [clf.classify(frame) for *_, frame in frames]
            report(f"{name} {kwargs or ''}", frames, [g.label for g in got],
                   [f" ({g.margin:+.2f})" for g in got], len(photos), names, quiet=args.quiet)  # fmt: skip
    if args.landmarks:  # each frame a photo on its own
        clf = LandmarkClassifier()
        got = [clf.classify(frame) for *_, frame in frames]
        report("landmarks (hand landmarks + ELM)", frames, [g.label for g in got], [f" ({g.margin:+.2f})" for g in got],
               len(photos), names, quiet=args.quiet)  # fmt: skip
    if args.mediapipe:
        peer = mediapipe_peer(np.stack([frame for *_, frame in frames]))
        if isinstance(peer, str):
            print(peer)
            return 0
        labels, ms = peer["labels"], peer["ms_per_frame"]
        report("MediaPipe Hands + finger rule", frames, labels, [""] * len(labels), len(photos), names,
               f", {ms:.1f} ms/frame", quiet=args.quiet)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
