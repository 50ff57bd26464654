"""Frames the gesture benchmarks read, their scoring, and the MediaPipe peer's answers on them."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
from pathlib import Path

import cv2
import numpy as np
from rps_perception.dataset import CLASSES, fit_to_camera, list_images, read_rgb
from rps_tutor_sim.hand_renderer import render_scene, scene_rng

HERE = Path(__file__).resolve().parent
PEER_PY = HERE / "peers" / ".venv-mediapipe" / "bin" / "python"
REAL_PHOTOS = HERE.parent / "tests" / "data" / "real_photos"
RELABELLED = {"messi5.jpg": "paper"}  # the kicking footballer's open hand is in view (SOURCES.md)
CLIP_FRAMES = 15  # a photo held before the camera for half a second at 30 Hz
DRIFT = (2.0, 1.0, 0.01)  # per frame: px of shift, degrees of turn, scale change (a hand held still)


def add_frame_source_args(ap: argparse.ArgumentParser, data_help: str = "an image folder instead") -> None:
    """The options that choose the frames a look bench reads: rendered (--n, --seed) or --data,
    thinned by --every."""
    ap.add_argument("--n", type=int, default=2000, help="rendered frames (without --data)")
    ap.add_argument("--seed", type=int, default=2, help="their seed (without --data)")
    ap.add_argument("--data", type=Path, default=None, help=data_help)
    ap.add_argument("--every", type=int, default=1, help="take every K-th frame")


def folder_frames(folder: Path) -> tuple[np.ndarray, list[str]]:
    """A labelled folder's images fitted to the camera's 320x240, and their labels (RELABELLED
    where a folder's label is wrong for what is in view)."""
    items = list_images(folder)
    return (np.stack([fit_to_camera(read_rgb(p)) for p, _ in items]),
            [RELABELLED.get(p.name, c) for p, c in items])  # fmt: skip


def rendered_frames(n: int, seed: int) -> tuple[np.ndarray, list[str]]:
    """``n`` freshly rendered 320x240 scenes of the simulated tutor, classes in turn."""
    scenes = [render_scene(CLASSES[i % 4], scene_rng(seed, i)) for i in range(n)]
    return np.stack([s.image for s in scenes]), [s.label for s in scenes]


def held_out(args) -> tuple[np.ndarray, list[str]]:
    """The frames chosen by :func:`add_frame_source_args`' options."""
    frames, truth = folder_frames(args.data) if args.data else rendered_frames(args.n, args.seed)
    every = getattr(args, "every", 1)
    return frames[::every], truth[::every]


def clips(frames: np.ndarray, truth: list[str], seed: int = 0, length: int = CLIP_FRAMES
          ) -> tuple[np.ndarray, list[str]]:  # fmt: skip
    """Video made of photos: each held for ``length`` frames while it drifts a little (shift,
    turn and scale, a random walk of DRIFT a frame), one clip after another.  A stand-in for a
    webcam clip of a hand held still: it exercises tracking, not a real hand's motion."""
    rng = np.random.default_rng(seed)
    out, labels = [], []
    for frame, label in zip(frames, truth, strict=True):
        h, w = frame.shape[:2]
        dx = dy = turn = 0.0
        scale = 1.0
        for _ in range(length):
            dx, dy = dx + rng.normal(0, DRIFT[0]), dy + rng.normal(0, DRIFT[0])
            turn, scale = turn + rng.normal(0, DRIFT[1]), scale * (1 + rng.normal(0, DRIFT[2]))
            m = cv2.getRotationMatrix2D((w / 2, h / 2), turn, scale)
            m[:, 2] += (dx, dy)
            out.append(cv2.warpAffine(frame, m, (w, h), borderMode=cv2.BORDER_REPLICATE))
            labels.append(label)
    return np.stack(out), labels


def score(labels: list[str], truth: list[str]) -> tuple[float, dict[str, float]]:
    """Accuracy and per-class recall."""
    acc = float(np.mean([a == b for a, b in zip(labels, truth, strict=True)]))
    per = {}
    for c in CLASSES:
        idx = [i for i, t in enumerate(truth) if t == c]
        if idx:
            per[c] = float(np.mean([labels[i] == c for i in idx]))
    return acc, per


def mediapipe_peer(frames: np.ndarray, video: bool = False) -> dict | str:
    """MediaPipe Hands 0.10.21 (legacy solution) with a finger rule on ``frames`` (N, H, W, 3)
    uint8 rgb, one thread, in its own venv: {"labels", "ms_per_frame", "landmarks"}; or a line
    saying why it did not run.  ``video``: frames in order, with its tracking."""
    if not PEER_PY.exists():
        return f"MediaPipe peer not set up ({PEER_PY} missing): bash bench/peers/setup_mediapipe.sh"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "frames.npy"
        np.save(path, frames)
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        cmd = [str(PEER_PY), str(HERE / "peers" / "mediapipe_peer.py"), str(path)] + (["--video"] if video else [])
        out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    if out.returncode != 0:
        return f"MediaPipe peer failed: {out.stderr.strip().splitlines()[-1] if out.stderr else out.returncode}"
    return json.loads(out.stdout.strip().splitlines()[-1])
