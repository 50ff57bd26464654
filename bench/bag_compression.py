"""A recorded session's bag with each chunk compression: size, time to write, time to report.

    .venv/bin/python bench/bag_compression.py BAG

BAG is a session's bag (``bash ros2_ws/session.sh`` writes one to ``ros2_ws/bags/<stamp>/bag``).
Its messages are written again, byte for byte and with their stamps, through the recorder's
``BagRecorder`` with zstd, lz4 and no compression, side by side; then ``rps-report``'s
``make_report`` reads each.  Prints the bag size, the write time (what the recorder spends
compressing, over the whole session) and the report time of each.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

from rosbags.rosbag2 import Reader
from rps_session.bag_writer import COMPRESSIONS, BagRecorder
from rps_session.report import make_report
from rps_session.trial_table import bag_bytes
from tqdm import tqdm


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=Path)
    args = ap.parse_args(argv)
    with Reader(args.bag) as reader:
        messages = [(c.topic, c.msgtype, t, bytes(raw)) for c, t, raw in
                    tqdm(reader.messages(), total=reader.message_count, desc="reading", unit="msg")]  # fmt: skip
    work = Path(tempfile.mkdtemp(prefix="bag-compression-"))
    try:
        print(f"{len(messages)} messages from {args.bag}")
        print(f"{'compression':12s} {'bag MB':>8s} {'write s':>8s} {'report s':>9s}")
        for compression in COMPRESSIONS:
            out = work / compression
            t0 = time.perf_counter()
            with BagRecorder(out, compression=compression, flush_interval_s=3600.0) as bag:
                for topic, msgtype, stamp, raw in messages:
                    bag.write(topic, msgtype, stamp, raw)
            write_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            make_report(out, work / f"report-{compression}", quiet=True)
            report_s = time.perf_counter() - t0
            print(f"{compression:12s} {bag_bytes(out) / 1e6:8.0f} {write_s:8.1f} {report_s:9.2f}", flush=True)
            shutil.rmtree(out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
