"""``rps-session-summary BAG [--out summary.json] [--trials trials.csv] [--minutes M] [--headline]``.

The session's summary, from its trial table (:mod:`rps_session.trial_table`, the same that
``rps-report`` writes), printed as JSON and written where asked.
"""

from __future__ import annotations

import json
import sys

from rps_common.files import atomic_write_bytes

from rps_common import cli
from rps_session.trial_table import read_session, write_trials_csv


def headline(s: dict) -> str:
    """The summary's main figures in one line."""
    pa = s["perception_accuracy"]
    perception = f"{pa:.1%}" if isinstance(pa, float) else pa
    return (f"{s['trials']} trials, {s['answered']} answered: {s['errors']} errors against the moves shown "
            f"({s['errors_for_perceived']} against the moves perceived), perception accuracy {perception}; "
            f"{s['touches']} touches; bag {s['bag_bytes'] / 1e6:.0f} MB")  # fmt: skip


MAX_MINUTES = 1e6  # minutes: a session of two years is a typo


def positive_minutes(text: str) -> float:
    """argparse type of ``--minutes``: a finite number > 0."""
    return cli.number(0, MAX_MINUTES, lo_open=True)(text)


def main(argv: list[str] | None = None) -> int:
    ap = cli.Parser(prog="rps-session-summary", description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=cli.existing)
    ap.add_argument("--out", type=cli.out_file, default=None, help="write the summary here (JSON)")
    ap.add_argument("--trials", type=cli.out_file, default=None, help="write the trial table here (CSV)")
    ap.add_argument("--minutes", type=positive_minutes, default=None,
                    help="session length: later trials are left out; the last 5 minutes end here")  # fmt: skip
    ap.add_argument("--headline", action="store_true", help="end with the main figures in one line")
    args = ap.parse_args(argv)
    try:
        table = read_session(args.bag, args.minutes)
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback, for a bad file
        print(f"rps-session-summary: {args.bag}: cannot read the bag ({type(exc).__name__}: {exc})", file=sys.stderr)
        return 2
    text = json.dumps(table.summary, indent=2)
    if args.out:
        atomic_write_bytes(args.out, (text + "\n").encode())
    if args.trials:
        write_trials_csv(args.trials, table.rows)
    print(text)
    if args.headline:
        print(headline(table.summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
