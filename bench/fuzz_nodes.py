"""Bad-input fuzzing of every node type: at least N generated bad messages each (default 100 000).

Uses the hypothesis strategies and drivers of ``tests/bad_input.py`` (the same ones the test
suite runs on a few hundred batches), in seeded rounds until each node has had N messages, and
prints per node type: messages, certainly-bad messages, rejections counted, crashes and
non-finite values found (both must be 0), and the time taken.

    .venv/bin/python bench/fuzz_nodes.py [--messages 100000] [--nodes learner gesture ...]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")
_share = Path(sys.prefix) / "share"
if _share.is_dir():
    os.environ["AMENT_PREFIX_PATH"] = os.pathsep.join(filter(None, [sys.prefix, os.environ.get("AMENT_PREFIX_PATH")]))

import logging  # noqa: E402

from bad_input import make_driver, node_types, rejected  # noqa: E402
from hypothesis import HealthCheck, given, seed, settings  # noqa: E402
from rosutil import ros_context  # noqa: E402

ROUND_EXAMPLES = 400  # hypothesis examples per seeded round


def fuzz(kind: str, target: int) -> dict:
    """Feed ``kind`` at least ``target`` generated messages; returns the counts."""
    stats = {"messages": 0, "certainly_bad": 0, "rejected": 0, "crashes": 0, "non_finite": 0, "rounds": 0}
    start = time.perf_counter()
    with ros_context() as (ctx, _):
        driver, strategy = make_driver(kind, ctx)
        first = rejected(driver)
        while stats["messages"] < target:

            @seed(stats["rounds"])
            @settings(max_examples=ROUND_EXAMPLES, database=None, deadline=None,
                      suppress_health_check=list(HealthCheck))  # fmt: skip
            @given(batch=strategy)
            def check(batch):
                before = rejected(driver)
                d = driver.deliver(batch)
                stats["messages"] += d.messages
                stats["certainly_bad"] += d.certainly_bad
                if rejected(driver) - before < d.certainly_bad:
                    raise AssertionError("a certainly bad message was not counted as rejected")
                driver.check()

            try:
                with contextlib.redirect_stdout(io.StringIO()):  # the monitor prints a line per trial
                    check()
            except AssertionError as exc:
                key = "non_finite" if "finite" in str(exc) else "crashes"
                stats[key] += 1
                print(f"  {kind}: {str(exc).splitlines()[0]}", file=sys.stderr)
            except Exception as exc:  # noqa: BLE001 - a crash is what we count
                stats["crashes"] += 1
                print(f"  {kind}: crash {type(exc).__name__}: {exc}", file=sys.stderr)
            stats["rounds"] += 1
            print(f"  {kind}: {stats['messages']} messages", end="\r", file=sys.stderr, flush=True)
        stats["rejected"] = rejected(driver) - first
        driver.node.destroy_node()
    stats["seconds"] = round(time.perf_counter() - start, 1)
    return stats


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--messages", type=int, default=100_000, help="messages per node type")
    ap.add_argument("--nodes", nargs="+", default=node_types(), choices=node_types())
    args = ap.parse_args()
    logging.getLogger().setLevel(logging.ERROR)
    rows = [(kind, fuzz(kind, args.messages)) for kind in args.nodes]
    print(f"\n{'node':<12} {'messages':>9} {'certainly bad':>14} {'rejected':>9} {'crashes':>8} {'NaN':>4} {'s':>7}")
    for kind, s in rows:
        print(f"{kind:<12} {s['messages']:>9} {s['certainly_bad']:>14} {s['rejected']:>9} {s['crashes']:>8} "
              f"{s['non_finite']:>4} {s['seconds']:>7}")  # fmt: skip
    return 1 if any(s["crashes"] or s["non_finite"] for _, s in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
