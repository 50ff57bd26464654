"""Gesture recognition: speed and accuracy of ours (skin filter + ELM) and of MediaPipe Hands.

    .venv/bin/python bench/gesture_speed.py [--n 2000] [--seed 2] [--data DIR] [--train-n 5000]

Held-out frames: ``--n`` freshly rendered 320x240 scenes (seed ``--seed``, never used for the
shipped model), or an image folder ``--data`` (e.g. your own photos), fitted to 320x240.
Prints, on one core: ms per frame for filter + features + ELM and the accuracy of the shipped
model, of the same without its second look at weak colour parts (``part_relook_margin``), without
its look at the graph segments of the skin mask, without its look at a dark frame brightened
(``dark_look``), without its last look (a frame with a colour cast white-balanced,
``balance_look``), with one look per frame (none of those) and with a second look at weak hands
(``relook_margin``);
the time to train an ELM on ``--train-n`` rendered images (feature extraction on all cores, and on
one); and, when bench/peers/setup_mediapipe.sh has been run,
MediaPipe Hands with a finger-counting rule on the same frames.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the target says
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
from rps_perception.classifier import GestureClassifier  # noqa: E402
from rps_perception.dataset import CLASSES, fit_to_camera, list_images, read_rgb  # noqa: E402
from rps_tutor_sim.hand_renderer import render_scene, scene_rng  # noqa: E402
from rps_tutor_sim.render_hands import render_dataset  # noqa: E402

from rps_perception import training  # noqa: E402

BENCH_RELOOK = 1.2  # the relook margin timed beside the default: the knee of accuracy against looks
#   (docs/perception.md, "an option for accuracy over speed")

HERE = Path(__file__).resolve().parent
PEER_PY = HERE / "peers" / ".venv-mediapipe" / "bin" / "python"


def mediapipe_labels(frames: np.ndarray) -> tuple[list[str], float] | str:
    """The MediaPipe peer's answers and ms per frame for ``frames`` (N, 240, 320, 3) uint8 rgb, one
    thread, in its own venv; or a line saying why it did not run."""
    if not PEER_PY.exists():
        return f"MediaPipe peer not set up ({PEER_PY} missing): bash bench/peers/setup_mediapipe.sh"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "frames.npy"
        np.save(path, frames)
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        out = subprocess.run([str(PEER_PY), str(HERE / "peers" / "mediapipe_peer.py"), str(path)],
                             capture_output=True, text=True, env=env, check=False)  # fmt: skip
    if out.returncode != 0:
        return f"MediaPipe peer failed: {out.stderr.strip().splitlines()[-1] if out.stderr else out.returncode}"
    res = json.loads(out.stdout.strip().splitlines()[-1])
    return res["labels"], float(res["ms_per_frame"])


def add_frame_source_args(ap: argparse.ArgumentParser, data_help: str = "an image folder instead") -> None:
    """The options that choose the frames a look bench reads: rendered (--n, --seed) or --data,
    thinned by --every."""
    ap.add_argument("--n", type=int, default=2000, help="rendered frames (without --data)")
    ap.add_argument("--seed", type=int, default=2, help="their seed (without --data)")
    ap.add_argument("--data", type=Path, default=None, help=data_help)
    ap.add_argument("--every", type=int, default=1, help="take every K-th frame")


def held_out(args) -> tuple[np.ndarray, list[str]]:
    if args.data:
        items = list_images(args.data)
        return np.stack([fit_to_camera(read_rgb(p)) for p, _ in items]), [c for _, c in items]
    scenes = [render_scene(CLASSES[i % 4], scene_rng(args.seed, i)) for i in range(args.n)]
    return np.stack([s.image for s in scenes]), [s.label for s in scenes]


def score(labels: list[str], truth: list[str]) -> tuple[float, dict[str, float]]:
    acc = float(np.mean([a == b for a, b in zip(labels, truth, strict=True)]))
    per = {}
    for c in CLASSES:
        idx = [i for i, t in enumerate(truth) if t == c]
        if idx:
            per[c] = float(np.mean([labels[i] == c for i in idx]))
    return acc, per


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--data", type=Path, default=None)
    ap.add_argument("--train-n", type=int, default=5000)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    frames, truth = held_out(args)
    source = f"folder {args.data}" if args.data else f"rendered, seed {args.seed}"
    print(f"held-out frames: {len(frames)} ({source})")

    # the shipped classifier, the same without its second look at weak colour parts, without its
    # graph-segment look, without its dark look, without its last look (a cast frame
    # white-balanced), with one look per frame (no retry through the wider and narrower skin
    # boxes, no segments, no dark or balance look) and
    # with a second look at weak hands, alternated pass by pass so that all see the same machine
    variants = {
        "ours (skin filter + ELM, shipped model)": GestureClassifier(),
        "ours, without the second look at weak colour parts (--part-relook-margin 0)": GestureClassifier(
            part_relook_margin=0.0
        ),
        "ours, without the graph-segment look (--no-segments)": GestureClassifier(segments=False),
        "ours, without the look at dark frames brightened (--no-dark-look)": GestureClassifier(dark_look=False),
        "ours, without the look at cast frames white-balanced (--no-balance-look)": GestureClassifier(
            balance_look=False
        ),
        "ours, one look per frame (--no-retry)": GestureClassifier(
            retry_skins=(), segments=False, dark_look=False, balance_look=False
        ),
        f"ours, weak hands looked at again (--relook-margin {BENCH_RELOOK})": GestureClassifier(
            relook_margin=BENCH_RELOOK
        ),
    }
    for clf in variants.values():
        for f in frames[:20]:
            clf.classify(f)
    # three passes, every frame timed: the median frame is what a quiet core gives; the mean
    # of the best pass is the figure compared with the target; a shared machine's stolen
    # cycles show in the spread between passes
    passes: dict[str, list[np.ndarray]] = {name: [] for name in variants}
    answers: dict[str, list[str]] = {}
    for _ in range(3):
        for name, clf in variants.items():
            per_frame, labels = [], []
            for f in frames:
                t0 = time.perf_counter()
                labels.append(clf.classify(f).label)
                per_frame.append(time.perf_counter() - t0)
            passes[name].append(np.array(per_frame) * 1000)
            answers[name] = labels
    for name, runs in passes.items():
        means = [p.mean() for p in runs]
        allp = np.concatenate(runs)
        acc_v, per_v = score(answers[name], truth)
        print(f"{name}: {min(means):.2f} ms/frame (best of 3 passes; passes "
              + ", ".join(f"{m:.2f}" for m in means) + f"; median frame {np.median(allp):.2f}, "
              f"p90 {np.percentile(allp, 90):.2f}), accuracy {acc_v:.4f}  "
              + " ".join(f"{k} {v:.3f}" for k, v in per_v.items()))  # fmt: skip
    first = next(iter(variants))
    ms = min(p.mean() for p in passes[first])
    acc, _ = score(answers[first], truth)

    if args.train_n:
        with tempfile.TemporaryDirectory() as tmp:
            render_dataset(Path(tmp), args.train_n, seed=1, quiet=True)
            items = list_images(tmp)
            for workers in (0, 1):
                t0 = time.perf_counter()
                samples = training.extract(items, workers)
                t1 = time.perf_counter()
                training.fit(samples)
                t2 = time.perf_counter()
                label = "all cores" if workers == 0 else "one core"
                print(f"training on {len(items)} images ({label}): {t2 - t0:.1f} s "
                      f"(features {t1 - t0:.1f} s, ELM fit {t2 - t1:.1f} s)")  # fmt: skip

    peer = mediapipe_labels(frames)
    if isinstance(peer, str):
        print(peer)
    else:
        labels, ms_p = peer
        acc_p, per_p = score(labels, truth)
        print(f"MediaPipe Hands 0.10.21 + finger rule: {ms_p:.2f} ms/frame, accuracy {acc_p:.4f}  "
              + " ".join(f"{k} {v:.3f}" for k, v in per_p.items()))  # fmt: skip
        print(f"ratio: ours is {ms_p / ms:.1f}x faster; accuracy {acc:.3f} vs {acc_p:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
