"""A file of the candidates and features extracted from training images (``rps-train-elm --cache``).

Extraction is most of a retrain's time (144 s of the 40000 masked frames on 2 cores, against 65-110 s
for a fit), and trying other hidden sizes, penalties or class weights on the same images needs
none of it again.  Each image's candidates are kept under its path, size and modification time
(and its hand mask's), so a changed, added or removed image is extracted again on its own.  The
whole file is dropped when the code that makes the candidates or their features changes: it
carries a fingerprint of those modules' source and of the numpy, OpenCV and numba versions.

The file is a plain ``.npz`` (no pickled objects): a JSON header, the rows of every image one after
another, and each image's first row.  Written to a temporary file and renamed, so an interrupted
run leaves the previous cache whole.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import sys
import zipfile
from collections.abc import Callable, Sequence
from importlib import import_module
from pathlib import Path

import cv2
import numba
import numpy as np
from rps_common.gesture_data import mask_path

from rps_perception import training
from rps_perception.features import N_FEATURES

CACHE_VERSION = 1
# the modules whose code decides an image's candidates and features (training's own fit does not)
SOURCE_MODULES = ("classifier", "dataset", "features", "graph_segments", "hand_finder", "image_kernels",
                  "kmeans", "skin_filter")  # fmt: skip
TRAINING_FUNCTIONS = ("_extract_one", "candidate_ious", "boxes_of")  # what training adds: the masks' overlaps


def fingerprint() -> str | None:
    """A digest of everything an extracted sample depends on: the feature code and the libraries
    (None when the code's source cannot be read, as from a zipped install: then no cache is used)."""
    h = hashlib.sha256(f"v{CACHE_VERSION} {N_FEATURES} {np.__version__} {cv2.__version__} {numba.__version__}".encode())
    try:
        for name in SOURCE_MODULES:
            h.update(inspect.getsource(import_module(f"rps_perception.{name}")).encode())
        for name in TRAINING_FUNCTIONS:
            h.update(inspect.getsource(getattr(training, name)).encode())
    except (OSError, TypeError):
        return None
    return h.hexdigest()


def image_key(path: str | Path, label: str) -> str:
    """What identifies one image's extraction: its path, size and mtime, and its hand mask's if any."""
    path = Path(path).resolve()
    st = path.stat()
    key = [str(path), label, st.st_size, st.st_mtime_ns]
    mask = mask_path(path, label)
    if mask.is_file():
        ms = mask.stat()
        key += [ms.st_size, ms.st_mtime_ns]
    return json.dumps(key)


def load(path: Path, code: str | None = None) -> dict[str, training.Sample]:
    """The samples in a cache file by image key; empty (and a word on stderr) when the file is
    missing, unreadable or made by other feature code (``code``: :func:`fingerprint`, if made already)."""
    if not path.is_file():
        return {}
    try:
        with np.load(path, allow_pickle=False) as f:
            header = json.loads(str(f["header"]))
            if header.get("fingerprint") != (code or fingerprint()):
                print(f"feature cache {path}: made by other feature code or libraries; extracting again",
                      file=sys.stderr)  # fmt: skip
                return {}
            start, feats, boxes = f["start"], f["feats"], f["boxes"]
            ious, alt_of, has_ious = f["ious"], f["alt_of"], f["has_ious"]
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
        print(f"feature cache {path}: unreadable ({exc}); extracting again", file=sys.stderr)
        return {}
    out = {}
    for i, (key, img, label) in enumerate(zip(header["keys"], header["paths"], header["labels"], strict=True)):
        rows = slice(int(start[i]), int(start[i + 1]))
        out[key] = training.Sample(img, label, feats[rows], boxes[rows], ious[rows] if has_ious[i] else None,
                                   alt_of[rows])  # fmt: skip
    return out


def save(path: Path, samples: dict[str, training.Sample], code: str | None = None) -> None:
    """Write samples by image key to a cache file (atomically), marked with ``code``
    (:func:`fingerprint`, made here if not given)."""
    keys = list(samples)
    items = [samples[k] for k in keys]
    start = np.zeros(len(items) + 1, np.int64)
    start[1:] = np.cumsum([len(s.feats) for s in items])

    def stacked(get: Callable, width: int | None, dtype) -> np.ndarray:
        shape = (0,) if width is None else (0, width)
        parts = [np.asarray(get(s), dtype).reshape((-1,) + shape[1:]) for s in items]
        return np.concatenate(parts) if parts else np.zeros(shape, dtype)

    header = {"fingerprint": code or fingerprint(), "keys": keys, "paths": [s.path for s in items],
              "labels": [s.label for s in items]}  # fmt: skip
    tmp = path.with_name(path.name + ".tmp.npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(
        tmp, header=np.array(json.dumps(header)), start=start,
        feats=stacked(lambda s: s.feats, N_FEATURES, np.float32), boxes=stacked(lambda s: s.boxes, 4, np.int64),
        ious=stacked(lambda s: s.ious if s.ious is not None else np.zeros(len(s.feats)), None, np.float64),
        alt_of=stacked(lambda s: s.alt_of if s.alt_of is not None else np.full(len(s.feats), -1), None, np.int64),
        has_ious=np.array([s.ious is not None for s in items], bool),
    )  # fmt: skip
    os.replace(tmp, path)


def extract(items: Sequence[tuple[Path, str]], cache: Path | None, workers: int = 0,
            progress: Callable[[int], None] | None = None) -> tuple[list[training.Sample], int]:  # fmt: skip
    """Samples of ``items`` as :func:`training.extract` gives them, those of unchanged images taken
    from the file ``cache`` (None: no cache), which is then rewritten to hold exactly these
    images; and how many were taken from it."""
    code = fingerprint() if cache is not None else None  # read once: it hashes the modules' source
    if cache is not None and code is None:
        print(f"feature cache {cache}: the feature code's source is not readable here; not used", file=sys.stderr)
        cache = None
    if cache is None:
        return training.extract(items, workers, progress), 0
    keys = [image_key(p, c) for p, c in items]
    known = load(cache, code)
    todo = [i for i, k in enumerate(keys) if k not in known]
    if progress and len(todo) < len(items):
        progress(len(items) - len(todo))
    fresh = training.extract([items[i] for i in todo], workers, progress) if todo else []
    for i, s in zip(todo, fresh, strict=True):
        known[keys[i]] = s
    samples = [known[k] for k in keys]
    samples = [training.Sample(str(p), s.label, s.feats, s.boxes, s.ious, s.alt_of)
               for (p, _), s in zip(items, samples, strict=True)]  # fmt: skip
    if todo or len(known) != len(keys):
        try:
            save(cache, dict(zip(keys, samples, strict=True)), code)
        except OSError as exc:  # the features are in hand: training goes on without the cache
            print(f"feature cache {cache}: not written ({exc})", file=sys.stderr)
    return samples, len(items) - len(todo)
