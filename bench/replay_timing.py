"""Replay timing: how closely `replay` keeps the recorded spacing of messages (p50 / p99).

    .venv/bin/python bench/replay_timing.py BAG [--seconds 60] [--rate 1]

Replays the first ``--seconds`` of BAG's contract topics (camera frames included) into a
recorder, then compares each message's time since the first with the recorded one:
|(t_replayed - t0') - (t_recorded - t0) / rate|.  ``--recorder process`` (default) runs the
recorder as its own process, as in real use; ``--recorder inline`` puts it in the replaying
process's executor, where its disk writes delay the next publication.
"""

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosutil import ros_context, spin_until  # noqa: E402
from rps_session.bag_reader import read_raw  # noqa: E402
from rps_session.record_node import RecordNode  # noqa: E402
from rps_session.replay import plan, play  # noqa: E402

from rps_common import topics  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=Path)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=1.0)
    ap.add_argument("--recorder", choices=["process", "inline"], default="process")
    args = ap.parse_args()
    msgs, _ = read_raw(args.bag)
    todo = [m for m in plan(msgs) if m.t - msgs[0].t <= args.seconds and m.topic in topics.CONTRACT]
    if args.recorder == "process":  # LOCALHOST discovery on a domain of its own
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        os.environ["ROS_DOMAIN_ID"] = str(150 + os.getpid() % 50)
    with tempfile.TemporaryDirectory() as tmp, ros_context() as (ctx, ex):
        proc = rec = None
        if args.recorder == "process":
            code = "import sys; from rps_session.record_node import main; sys.exit(main())"
            proc = subprocess.Popen([sys.executable, "-c", code, "--ros-args", "-p", f"output:={tmp}/b"])
        else:
            rec = RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=f"{tmp}/b")])
            ex.add_node(rec)
        player = Node("replay", context=ctx)
        pubs = {
            t: player.create_publisher(topics.message_class(t), t, topics.qos_profile(t))
            for t in {m.topic for m in todo}
        }
        ex.add_node(player)
        spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), timeout=30)
        time.sleep(0.5)
        n = play(todo, lambda m: pubs[m.topic].publish(m.data), lambda s: ex.spin_once(timeout_sec=s), rate=args.rate)
        if proc is not None:
            spin_until(ex, lambda: False, timeout=2.0)  # the last messages reach the recorder
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=30)
        else:
            spin_until(ex, lambda: sum(rec.bag.counts.values()) >= n, timeout=10)
            rec.destroy_node()
        again, _ = read_raw(f"{tmp}/b")
    # match replayed messages to the plan by (topic, data) in order
    sent = {}
    for m in todo:
        sent.setdefault((m.topic, m.data), []).append(m.t)
    pairs = []
    for m in again:
        ts = sent.get((m.topic, m.data))
        if ts:
            pairs.append((ts.pop(0), m.t))
    rec_t = np.array([a for a, _ in pairs])
    rep_t = np.array([b for _, b in pairs])
    err = np.abs((rep_t - rep_t.min()) - (rec_t - rec_t.min()) / args.rate) * 1000
    err -= np.median(err)  # a constant offset is not a timing error
    err = np.abs(err)
    p50, p99 = np.percentile(err, [50, 99])
    print(f"recorder {args.recorder}: {len(pairs)} of {n} messages back ({len(todo)} planned), rate {args.rate}: "
          f"timing error p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {err.max():.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
