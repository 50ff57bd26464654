"""How much disk a session needs, and whether its folder has it (session.sh asks before it starts).

The recorder writes every contract topic; the camera dominates. Figures are the README session's
bag (20 simulated minutes, zstd chunks, every rendered frame kept: 174 MB) and, for a live session,
JPEG frames around each trial; both are rounded up, since a bag that outgrows the disk stops the
session.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from rps_common.files import nearest_existing

MB_PER_MINUTE = {  # MB of bag per simulated minute, by session kind
    "sim": 10.0,  # 174 MB / 20 min = 8.7 with zstd and every rendered frame
    "live": 15.0,  # 30 Hz JPEG frames of 320x240 (~10 kB) for ~5 s around each trial of 6-12 s
    "none": 3.0,  # --record-camera none: skin arrays and learner state at 10x
}
MARGIN = 1.5  # the space asked for: the estimate times this (checkpoints, logs, the report)


def free_mb(folder: str | Path) -> float:
    """MB free to an unprivileged writer in ``folder`` or its nearest existing parent."""
    return shutil.disk_usage(nearest_existing(folder)).free / 1e6


def free_space_note(folder: str | Path) -> str:
    """'N MB free in FOLDER', for messages about a full disk."""
    return f"{free_mb(folder):.0f} MB free in {Path(folder).resolve()}"


def needed_mb(minutes: float, kind: str) -> float:
    """MB a session of ``minutes`` of ``kind`` ('sim', 'live', 'none') should have free."""
    return minutes * MB_PER_MINUTE[kind] * MARGIN


def main(argv: list[str] | None = None) -> int:
    """``python -m rps_session.disk_space FOLDER MINUTES KIND``: exit 2 with one line when the
    folder has clearly too little space for the session."""
    ap = argparse.ArgumentParser(prog="rps_session.disk_space", description=__doc__)
    ap.add_argument("folder")
    ap.add_argument("minutes", type=float)
    ap.add_argument("kind", choices=sorted(MB_PER_MINUTE))
    args = ap.parse_args(argv)
    need, free = needed_mb(args.minutes, args.kind), free_mb(args.folder)
    if free < need:
        print(f"session.sh: {Path(args.folder).resolve()} has {free:.0f} MB free; a {args.minutes:g}-minute "
              f"session needs about {need:.0f} MB ({MB_PER_MINUTE[args.kind]:g} MB per minute of bag, "
              f"x{MARGIN:g}): free some space or choose another --out", file=sys.stderr)  # fmt: skip
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
