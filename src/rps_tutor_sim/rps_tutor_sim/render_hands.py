"""``rps-render-hands``: write an image-folder data set of rendered camera frames.

    rps-render-hands --out DIR --n N --seed S [--start K] [--workers W] [--masks]

writes ``DIR/{rock,paper,scissors,none}/NNNNN.png`` (classes in turn, so balanced), image i
drawn from its own generator (seed S, index i): any image can be re-made alone, and the set
does not depend on the number of workers.
"""

from __future__ import annotations

import os
import sys
from multiprocessing import get_context
from pathlib import Path

import cv2
import numpy as np
from rps_common.gesture_data import MASKS_DIR, mask_path
from tqdm import tqdm

from rps_common import cli
from rps_tutor_sim.hand_renderer import CLASSES, render_scene, scene_rng


def _render_one(job: tuple[str, int, int, bool]) -> str:
    out, seed, i, masks = job
    label = CLASSES[i % len(CLASSES)]
    scene = render_scene(label, scene_rng(seed, i))
    path = Path(out) / label / f"{i:05d}.png"
    if not cv2.imwrite(str(path), scene.image[:, :, ::-1]):
        raise OSError(f"could not write {path}")
    if masks:
        mpath = mask_path(path, label)
        if not cv2.imwrite(str(mpath), scene.hand_mask.astype(np.uint8) * 255):
            raise OSError(f"could not write {mpath}")
    return label


def render_dataset(
    out: Path, n: int, seed: int, workers: int = 0, quiet: bool = False, start: int = 0, masks: bool = False
) -> dict[str, int]:
    """Render frames ``start`` .. ``start + n - 1`` of set ``seed`` into ``out``; returns images per class.

    With ``masks``, each frame's hand mask is written too (``out/masks/<class>/``), and
    ``rps-train-elm`` then labels the regions of that frame by their overlap with the hand
    instead of guessing which region is the hand."""
    for label in CLASSES:
        (out / label).mkdir(parents=True, exist_ok=True)
        if masks:
            (out / MASKS_DIR / label).mkdir(parents=True, exist_ok=True)
    jobs = [(str(out), seed, i, masks) for i in range(start, start + n)]
    counts = dict.fromkeys(CLASSES, 0)
    workers = workers or os.cpu_count() or 1
    bar = tqdm(total=n, unit="img", disable=quiet, desc="render")
    if workers == 1:
        results = map(_render_one, jobs)
        for label in results:
            counts[label] += 1
            bar.update()
    else:
        with get_context("fork").Pool(workers) as pool:
            for label in pool.imap_unordered(_render_one, jobs, chunksize=16):
                counts[label] += 1
                bar.update()
    bar.close()
    return counts


def main(argv: list[str] | None = None) -> int:
    ap = cli.Parser(prog="rps-render-hands", description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, type=cli.out_dir, help="output folder")
    ap.add_argument("--n", type=cli.integer(1, 10_000_000), default=2000, help="number of images (default 2000)")
    ap.add_argument("--seed", type=cli.integer(0, 2**31 - 1), default=0, help="seed of the set (default 0)")
    ap.add_argument("--start", type=cli.integer(0, 10_000_000), default=0,
                    help="index of the first image (to extend a set; default 0)")  # fmt: skip
    ap.add_argument("--workers", type=cli.integer(0, 1024), default=0, help="processes (default: all cores)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--masks", action="store_true", help="also write each frame's hand mask to OUT/masks/")
    args = ap.parse_args(argv)
    if args.n < 1:
        ap.error("--n must be >= 1")
    if args.start < 0:
        ap.error("--start must be >= 0")
    counts = render_dataset(args.out, args.n, args.seed, args.workers, args.quiet, args.start, args.masks)
    print(f"wrote {sum(counts.values())} images to {args.out}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
