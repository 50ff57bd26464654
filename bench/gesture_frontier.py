"""Gesture recognition: accuracy against time for the shipped model's settings, as a figure.

    .venv/bin/python bench/gesture_frontier.py [--n 2000] [--seed 2] [--data DIR] [--passes 2]
                                               [--out docs/figures/gesture_frontier.png]

Each setting is one way of running the shipped model that trades time for accuracy: one look
per frame (no retry boxes, no segments, no dark or balance look), the default without the look
that cuts the skin mask into graph segments (``no segments``), without the look at a dark frame
brightened (``no dark look``), without the last look at a cast frame white-balanced (``no balance
look``), without its second look at weak colour parts (``no part relook``), the default, and a
second look at weak hands at several ``relook_margin`` values.  Every setting classifies the same
held-out frames (``--n`` rendered scenes of seed ``--seed``, or the folder ``--data``), and all
settings are timed in one process,
on one core, in turns over blocks of 50 frames, so that a change of the machine's speed during
the run touches them all alike.  Prints one line per setting (ms per frame, best pass, and
accuracy) and draws accuracy against ms per frame with the targets (98 %, 2 ms).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the target says
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from frames import held_out  # noqa: E402
from rps_perception.classifier import GestureClassifier  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BLOCK = 50  # frames a setting classifies before the next one's turn
TARGET_ACCURACY = 0.98  # issue 3's targets
TARGET_MS = 2.0
SETTINGS = (  # (name, GestureClassifier keyword arguments)
    ("one look", {"retry_skins": (), "segments": False, "dark_look": False, "balance_look": False}),
    ("no segments", {"segments": False}),
    ("no dark look", {"dark_look": False}),
    ("no balance look", {"balance_look": False}),
    ("no part relook", {"part_relook_margin": 0.0}),
    ("default", {}),
    ("relook 0.5", {"relook_margin": 0.5}),
    ("relook 0.8", {"relook_margin": 0.8}),
    ("relook 1.2", {"relook_margin": 1.2}),
    ("relook 2.0", {"relook_margin": 2.0}),
)

LABEL_AT = {"no part relook": (6, -12), "no segments": (-62, -3), "no balance look": (-78, 4),
            "no dark look": (8, -16), "default": (-40, 12), "relook 0.5": (10, -10), "relook 0.8": (0, 14),
            "relook 1.2": (8, 4), "relook 2.0": (-20, 8)}  # points:
#   the settings near the knee sit close together


def measure(frames: np.ndarray, truth: list[str], passes: int) -> list[dict]:
    """Accuracy and the best pass's ms per frame of every setting."""
    clfs = [GestureClassifier(**kwargs) for _, kwargs in SETTINGS]
    out = []
    for (name, _), clf in zip(SETTINGS, clfs, strict=True):
        labels = [clf.classify(f).label for f in frames]
        out.append({"setting": name, "accuracy": float(np.mean([a == b for a, b in zip(labels, truth, strict=True)]))})
    spent = np.zeros((passes, len(clfs)))
    for p in range(passes):
        for start in range(0, len(frames), BLOCK):
            block = frames[start : start + BLOCK]
            order = range(len(clfs)) if (start // BLOCK + p) % 2 == 0 else reversed(range(len(clfs)))
            for k in order:
                t0 = time.perf_counter()
                for f in block:
                    clfs[k].classify(f)
                spent[p, k] += time.perf_counter() - t0
        print(f"pass {p + 1}: " + ", ".join(f"{s['setting']} {spent[p, k] / len(frames) * 1e3:.2f} ms"
                                           for k, s in enumerate(out)), flush=True)  # fmt: skip
    for k, row in enumerate(out):
        row["ms_per_frame"] = float(spent[:, k].min() / len(frames) * 1e3)
    return out


def draw(rows: list[dict], path: Path, title: str) -> Path:
    """Accuracy against ms per frame, one point a setting, with the targets."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    ms = [r["ms_per_frame"] for r in rows]
    acc = [100 * r["accuracy"] for r in rows]
    ax.plot(ms, acc, "o-", color="tab:blue")
    for r, x, y in zip(rows, ms, acc, strict=True):
        ax.annotate(r["setting"], (x, y), textcoords="offset points", xytext=LABEL_AT.get(r["setting"], (5, 6)),
                    fontsize=8)  # fmt: skip
    ax.axhline(100 * TARGET_ACCURACY, color="tab:red", ls="--", lw=1)
    ax.axvline(TARGET_MS, color="tab:red", ls="--", lw=1)
    ax.text(TARGET_MS, 100 * TARGET_ACCURACY, " targets: 98 %, 2 ms", color="tab:red", fontsize=8, va="bottom")
    ax.set_xlabel("ms per frame, one core")
    ax.set_ylabel("accuracy, % of frames")
    ax.set_xlim(0, max(max(ms), TARGET_MS) * 1.15)
    ax.set_ylim(min(acc) - 1.0, 100 * TARGET_ACCURACY + 0.8)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=2000, help="rendered held-out frames (without --data)")
    ap.add_argument("--seed", type=int, default=2, help="their seed (not one the shipped model saw)")
    ap.add_argument("--data", type=Path, default=None, help="an image folder instead of rendered frames")
    ap.add_argument("--passes", type=int, default=2, help="timed passes over the frames (the best is kept)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "gesture_frontier.png")
    args = ap.parse_args(argv)
    if args.passes < 1 or args.n < 1:
        ap.error("--passes and --n must be at least 1")
    frames, truth = held_out(args)
    rows = measure(frames, truth, args.passes)
    for r in rows:
        print(f"{r['setting']:>11s}: {r['ms_per_frame']:.2f} ms/frame, accuracy {r['accuracy']:.4f}")
    where = str(args.data) if args.data else f"{len(frames)} rendered frames (seed {args.seed})"
    print(f"figure: {draw(rows, args.out, f'shipped model, {where}')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
