"""Gesture readers side by side: both front ends and MediaPipe Hands, on photos and on video.

    .venv/bin/python bench/gesture_speed.py [--data DIR ...] [--n 2000] [--seed 2] [--clips]
                                            [--no-peer] [--json FILE]

Frame sets: every ``--data`` folder (default: tests/data/real_photos, the real photos in the
repository; add your own, e.g. the MediaPipe gesture photos) fitted to the camera's 320x240, and
``--n`` freshly rendered frames of the simulated tutor (seed ``--seed``, never trained on; 0: none).
Readers, each on one thread, in one run: the landmark front end (hand landmarks + ELM), the skin
front end (skin filter + ELM, the paper's), and MediaPipe Hands 0.10.21 (legacy solution, full
models) with a finger rule, when bench/peers/setup_mediapipe.sh has been run.

Photos: each frame read on its own (the landmark front end and MediaPipe detect a palm in every
frame).  Video (``--clips``, on for the photo folders): each photo held CLIP_FRAMES frames while
it drifts (frames.clips), read in order with tracking; a stand-in for a webcam clip, labelled as
such.  Printed per set and reader: accuracy, per-class recall, ms a frame (mean of every frame
timed, and the median); for the landmark front end and MediaPipe, how well their landmarks agree
(mean point distance in % of the hand's size, the diagonal of MediaPipe's points' box, and the
share of frames where both or neither find a hand); the teaching time: landmarks of 160
rendered frames (40 a class) and the ELM fit on them; and the landmark front end's time by step
on one real photo.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the targets say
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
from frames import REAL_PHOTOS, clips, folder_frames, mediapipe_peer, rendered_frames, score  # noqa: E402
from rps_perception.classifier import GestureClassifier, limit_blas_threads  # noqa: E402
from rps_perception.landmark_classifier import LandmarkClassifier, train_landmark_model  # noqa: E402

WARM_UP = 5  # frames each reader reads before the timed pass
TEACH_PER_CLASS = 40  # frames a class in the teaching measurement (rps-collect-gestures' default)


def read_all(reader, frames: np.ndarray) -> tuple[list, np.ndarray]:
    """Every frame's answer and its time in ms, after WARM_UP frames read untimed (first calls
    compile and fill caches; a tracker is reset after them)."""
    for f in frames[:WARM_UP]:
        reader.classify(f)
    if hasattr(reader, "reset"):
        reader.reset()
    answers, times = [], []
    for f in frames:
        t0 = time.perf_counter()
        answers.append(reader.classify(f))
        times.append(time.perf_counter() - t0)
    return answers, np.array(times) * 1e3


def agreement(ours: list, peer: list) -> dict:
    """Landmark agreement of ours with MediaPipe's: mean point distance in % of the hand's size
    (the diagonal of MediaPipe's points' box) where both find a hand, and the share of frames
    where both or neither do."""
    errors, same = [], 0
    for result, theirs in zip(ours, peer, strict=True):
        mine = None if result.hand is None else result.hand.points[:, :2]
        same += (mine is None) == (theirs is None)
        if mine is not None and theirs is not None:
            theirs = np.asarray(theirs)
            size = np.linalg.norm(theirs.max(0) - theirs.min(0))
            errors.append(100 * np.linalg.norm(mine - theirs, axis=1).mean() / max(size, 1e-9))
    return {"point_error_pct": float(np.mean(errors)) if errors else float("nan"), "both_found": len(errors),
            "detection_agreement": same / max(len(ours), 1)}  # fmt: skip


def line(name: str, labels: list[str], truth: list[str], ms: np.ndarray | float) -> dict:
    acc, per = score(labels, truth)
    mean, median = (float(np.mean(ms)), float(np.median(ms))) if np.ndim(ms) else (float(ms), float("nan"))
    print(f"  {name:<44} accuracy {acc:.4f} ({sum(a == b for a, b in zip(labels, truth, strict=True))}"
          f"/{len(truth)})  {mean:6.2f} ms/frame (median {median:.2f})  "
          + " ".join(f"{k} {v:.3f}" for k, v in per.items()))  # fmt: skip
    return {"accuracy": acc, "per_class": per, "ms_mean": mean, "ms_median": median}


def bench_set(name: str, frames: np.ndarray, truth: list[str], video: bool, peer: bool) -> dict:
    mode = "video, tracked" if video else "photos, each frame alone"
    print(f"{name}: {len(frames)} frames ({mode})")
    out: dict = {"frames": len(frames), "mode": mode}
    landmarks = LandmarkClassifier(track=video)
    ours, ms = read_all(landmarks, frames)
    out["landmarks"] = line("landmarks (hand landmarks + ELM)", [r.label for r in ours], truth, ms)
    out["landmarks"]["palm_runs"] = landmarks.landmarker.palm_runs - WARM_UP * (not video)
    skin, ms_skin = read_all(GestureClassifier(), frames)
    out["skin"] = line("skin (skin filter + ELM, the paper's)", [r.label for r in skin], truth, ms_skin)
    if peer:
        res = mediapipe_peer(frames, video=video)
        if isinstance(res, str):
            print("  " + res)
        else:
            out["mediapipe"] = line("MediaPipe Hands 0.10.21 + finger rule", res["labels"], truth, res["ms_per_frame"])
            out["agreement"] = agreement(ours, res["landmarks"])
            a = out["agreement"]
            print(f"  landmark agreement with MediaPipe: {a['point_error_pct']:.1f} % of hand size over "
                  f"{a['both_found']} frames both read, detection agreement {a['detection_agreement']:.3f}")
    return out


def teaching(seed: int) -> dict:
    """Time to teach: the landmarks of TEACH_PER_CLASS rendered frames a class, then the ELM fit."""
    frames, truth = rendered_frames(4 * TEACH_PER_CLASS, seed)
    reader = LandmarkClassifier()
    t0 = time.perf_counter()
    hands = [reader.hand(f) for f in frames]
    t1 = time.perf_counter()
    found = [(h.points, lab) for h, lab in zip(hands, truth, strict=True) if h is not None]
    train_landmark_model([p for p, _ in found], [lab for _, lab in found])
    t2 = time.perf_counter()
    print(f"teaching: landmarks of {len(frames)} frames {t1 - t0:.2f} s ({len(found)} hands), "
          f"ELM fit {t2 - t1:.3f} s, together {t2 - t0:.2f} s")
    return {"frames": len(frames), "hands": len(found), "landmarks_s": t1 - t0, "fit_s": t2 - t1}


def profile_steps(frame: np.ndarray, repeats: int = 50) -> dict:
    """ms of each step of the landmark front end on one photo, each step run ``repeats`` times."""
    from rps_perception.hand_landmarker import crop_region
    from rps_perception.palm_detection import as_unit_float, decode_palms, letterbox, weighted_nms

    reader = LandmarkClassifier()
    lm = reader.landmarker
    hand = lm.find(frame)
    unit = as_unit_float(frame)
    tensor, _ = letterbox(unit)
    raw = lm.palm_model(tensor)
    crop = crop_region(unit, hand.region) if hand is not None else None
    decode = lambda: weighted_nms(*decode_palms(raw["Identity"][0], raw["Identity_1"][0]))
    steps = {"to float": lambda: as_unit_float(frame), "letterbox": lambda: letterbox(unit),
             "palm model": lambda: lm.palm_model(tensor), "decoding + NMS": decode}  # fmt: skip
    if hand is not None:
        steps |= {"crop": lambda: crop_region(unit, hand.region), "landmark model": lambda: lm.landmark_model(crop),
                  "features + ELM": lambda: reader.read_hand(hand)}  # fmt: skip
    steps["whole photo"] = lambda: reader.classify(frame)
    out = {}
    for name, step in steps.items():
        step()
        t0 = time.perf_counter()
        for _ in range(repeats):
            step()
        out[name] = (time.perf_counter() - t0) * 1e3 / repeats
    print("landmark front end, one photo, by step: " + ", ".join(f"{k} {v:.2f} ms" for k, v in out.items()))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, action="append", default=None, help="labelled photo folder (repeatable)")
    ap.add_argument("--n", type=int, default=2000, help="rendered frames (0: none)")
    ap.add_argument("--seed", type=int, default=2, help="seed of the rendered frames")
    ap.add_argument("--no-clips", action="store_true", help="no video made of the photo folders")
    ap.add_argument("--no-peer", action="store_true", help="leave MediaPipe out")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this file")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    limit_blas_threads()
    peer = not args.no_peer
    report: dict = {}
    for folder in args.data or [REAL_PHOTOS]:
        frames, truth = folder_frames(folder)
        report[f"{folder} photos"] = bench_set(f"{folder}", frames, truth, False, peer)
        if not args.no_clips:
            video, vtruth = clips(frames, truth)
            report[f"{folder} video"] = bench_set(f"{folder} as video", video, vtruth, True, peer)
    if args.n:
        frames, truth = rendered_frames(args.n, args.seed)
        report[f"rendered seed {args.seed}"] = bench_set(f"rendered, seed {args.seed}", frames, truth, False, peer)
    report["teaching"] = teaching(args.seed + 1000)
    report["steps"] = profile_steps(folder_frames(REAL_PHOTOS)[0][-1])  # handSrc.jpg, an open hand
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
