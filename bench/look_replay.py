"""Gesture recognition: what each later look adds, from one pass that makes every look of every frame.

    .venv/bin/python bench/look_replay.py [--n 2000] [--seed 2] [--data DIR] [--every K]
                                          [--without "retry 2,segments"] [--figure PNG] [--json]

Each frame's every look is made once, with its answer and time (``bench/looks/replay.py``);
the classifier's choice is then replayed with each later look left out in turn, and with all of
them (one look), and with any ``--without`` set.  Prints one line per policy: accuracy, ms per
frame (the looks it made), looks per frame, and the frames it alone reads right or wrong against
all looks (the looks' rescues are the losses of the policy without them), with McNemar's exact
p-value of that split (how likely a split so uneven is between two equally good readers: a few
frames' difference on 2000 is often chance).  It also checks that the replay of all looks gives
``classify``'s answer on every frame, and splits the time, looks and accuracy of all looks by the
frames' true class (a frame without a hand gets every look).  One core, as the speed target says;
the times are those of one pass, so compare them within a run, not across runs
(``bench/gesture_frontier.py`` times settings in turns).  ``--figure`` draws what each later look
adds and costs.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from frames import add_frame_source_args, held_out  # noqa: E402
from looks.replay import by_class, compare, look_names, record, replay  # noqa: E402
from rps_perception.classifier import GestureClassifier, limit_blas_threads  # noqa: E402
from tqdm import tqdm  # noqa: E402


def policy_name(without: tuple[str, ...], names: list[str]) -> str:
    if not without:
        return "all looks"
    if set(without) >= set(names):
        return "the first look only"
    return "without " + " + ".join(without)


def figure(results: list, names: list[str], path: Path) -> None:
    """What each later look adds (accuracy points) and costs (ms per frame): all looks against the
    policy without it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = results[0]
    single = [r for r in results[1:] if len(r.without) == 1]
    labels = [r.without[0] for r in single]
    gain = [100 * (base.accuracy - r.accuracy) for r in single]
    cost = [base.ms_per_frame - r.ms_per_frame for r in single]
    fig, (a, b) = plt.subplots(1, 2, figsize=(8.0, 0.5 * len(single) + 1.6), dpi=120, sharey=True)
    y = range(len(single))
    a.barh(y, gain, color="C2")
    a.set_yticks(y, labels)
    a.invert_yaxis()
    a.set_xlabel("accuracy points it adds")
    b.barh(y, cost, color="C3")
    b.set_xlabel("ms per frame it costs")
    for ax in (a, b):
        ax.axvline(0, color="k", lw=0.6)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(f"Each later look against all looks ({100 * base.accuracy:.2f} % at {base.ms_per_frame:.2f} ms; "
                 "replayed from one pass)", fontsize=9)  # fmt: skip
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_frame_source_args(ap)
    ap.add_argument("--without", action="append", default=[],
                    help="one more policy: looks to leave out, comma-separated (repeatable)")
    ap.add_argument("--figure", type=Path, default=None, help="PNG of what each later look adds and costs")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args()
    frames, truth = held_out(args)
    frames, truth = frames[:: args.every], truth[:: args.every]
    clf = GestureClassifier()
    with limit_blas_threads():
        for f in frames[:20]:  # warm the caches and the compiled kernels
            clf.classify(f)
        records = [record(clf, f, t) for f, t in tqdm(zip(frames, truth, strict=True), total=len(frames),
                                                     desc="looks", disable=args.json)]  # fmt: skip
        same = sum(replay(clf, r)[0].label == clf.classify(f).label for r, f in zip(records, frames, strict=True))
    names = look_names(records)
    policies = [(n,) for n in names] + [tuple(names)]
    policies += [tuple(s.strip() for s in w.split(",") if s.strip()) for w in args.without]
    results = compare(clf, records, policies)
    classes = by_class(clf, records)
    if args.json:
        print(json.dumps({"frames": len(records), "replay_matches_classify": same,
                          "policies": [{**r.__dict__, "p_value": r.p_value} for r in results],
                          "by_class": [c.__dict__ for c in classes]}))  # fmt: skip
    else:
        print(f"{len(records)} frames; the replay of all looks gives classify's answer on {same}")
        print(f"{'policy':38s} {'accuracy':>8s} {'ms/frame':>8s} {'looks':>6s} {'gains':>6s} {'losses':>6s} "
              f"{'p':>6s}")  # fmt: skip
        for r in results:
            name = policy_name(r.without, names)
            print(f"{name:38s} {r.accuracy:8.4f} {r.ms_per_frame:8.3f} {r.looks_per_frame:6.2f} "
                  f"{r.gains:6d} {r.losses:6d} {r.p_value:6.3f}")  # fmt: skip
        total = sum(c.frames * c.ms_per_frame for c in classes)
        print("all looks, by true class:")
        for c in classes:
            share = 100 * c.frames * c.ms_per_frame / total
            print(f"  {c.truth:10s} {c.frames:5d} frames  accuracy {c.accuracy:.4f}  {c.ms_per_frame:6.3f} ms/frame  "
                  f"{c.looks_per_frame:4.2f} looks  ({share:.0f} % of the time)")  # fmt: skip
    if args.figure:
        figure(results, names, args.figure)
    return 0 if same == len(records) else 1


if __name__ == "__main__":
    sys.exit(main())
