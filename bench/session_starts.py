"""Short sessions started two at a time, as a loaded machine sees them: does every bag start after
the session's first clock tick, does anything outlive its session, and do the trial counts match
a session run alone?

    .venv/bin/python bench/session_starts.py --pairs 50     # 100 sessions of 1 minute, ~40 min

Each pair runs ``ros2_ws/session.sh --minutes M --seed S`` twice at once (seeds S and S + 1000,
each its own domain); a solo run of each seed is the reference for its trial count. Prints one
line per pair and the totals.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(seed: int, minutes: float, out: Path) -> subprocess.Popen:
    """Start one session (no ROS_DOMAIN_ID: each picks a free one)."""
    env = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}
    return subprocess.Popen(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--minutes", str(minutes), "--seed",
                             str(seed), "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, env=env)  # fmt: skip


def early_messages(bag: Path) -> int:
    """Messages (other than /clock) stamped before the bag's first /clock."""
    from rps_session.bag_reader import read_raw

    messages, _ = read_raw(bag)
    ticks = [m.t for m in messages if m.topic == "/clock"]
    first = min(ticks) if ticks else float("inf")
    return sum(1 for m in messages if m.topic != "/clock" and m.t < first)


def orphans(out: Path) -> int:
    """Processes still running whose command line names the session's folder."""
    found = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True).stdout.split()
    return len(found)


def trials(out: Path) -> int:
    return json.loads((out / "summary.json").read_text())["trials"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, default=50)
    ap.add_argument("--minutes", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=500)
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="session_starts_"))
    totals = {"sessions": 0, "failed": 0, "early": 0, "orphans": 0, "off_by_more_than_1": 0}
    solo: dict[int, int] = {}
    t0 = time.monotonic()
    for i in range(args.pairs):
        seeds = (args.seed + i, args.seed + 1000 + i)
        outs = [work / f"pair{i}_{s}" for s in seeds]
        procs = [run(s, args.minutes, o) for s, o in zip(seeds, outs, strict=True)]
        errors = [p.communicate(timeout=900)[1] for p in procs]
        codes = [p.returncode for p in procs]
        time.sleep(1.0)
        line = []
        for s, o, rc, err in zip(seeds, outs, codes, errors, strict=True):
            totals["sessions"] += 1
            if rc != 0 or not (o / "summary.json").is_file():
                totals["failed"] += 1
                last = err.strip().splitlines()[-1] if err.strip() else ""
                line.append(f"seed {s}: rc {rc} ({last})")
                continue
            early, left = early_messages(o / "bag"), orphans(o)
            if s not in solo:
                ref = work / f"solo_{s}"
                run(s, args.minutes, ref).wait(timeout=900)
                solo[s] = trials(ref)
            diff = trials(o) - solo[s]
            totals["early"] += early
            totals["orphans"] += left
            totals["off_by_more_than_1"] += abs(diff) > 1
            line.append(f"seed {s}: {trials(o)} trials (solo {solo[s]}), {early} early, {left} left running")
        print(f"pair {i + 1}/{args.pairs}: " + "; ".join(line), flush=True)
    print(f"{totals['sessions']} sessions of {args.minutes:g} min, two at a time, in {time.monotonic() - t0:.0f} s: "
          f"{totals['failed']} failed, {totals['early']} messages stamped before the first clock tick, "
          f"{totals['orphans']} processes left running, {totals['off_by_more_than_1']} trial counts off the solo "
          "run's by more than 1")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
