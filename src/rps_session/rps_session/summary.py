"""A session's trials and summary, read from its bag (evaluation code: it may know the rules).

``rps-session-summary BAG [--out summary.json] [--minutes M]``

A trial starts at a ``/rps/robot_move``; its tutor move is the first ``/rps/tutor_move`` within
``PAIR_WINDOW`` s, its answer the first ``/rps/answer`` after that, its feedback the reward
summed until the next trial (a late touch can fall into the next trial: delays reach 5 s).
An answer is an error when it is wrong for the two moves the learner was given (Table I);
the perception of the tutor's move is taken as it was.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rps_interfaces.files import atomic_write_bytes
from rps_interfaces.protocol import PAIR_WINDOW
from rps_interfaces.vocabulary import Move, Outcome

from rps_interfaces import topics
from rps_session.bag_reader import read_bag
from rps_tutor_sim import rules

WANTED = (topics.ROBOT_MOVE, topics.TUTOR_MOVE, topics.ANSWER, topics.REWARD, topics.LEARNER_PATHWAYS)


def read_events(bag: str | Path) -> dict[str, list[tuple[float, object]]]:
    """(time s, value) of the game topics of a bag, in time order (a cut-short bag as far as it goes)."""
    contents = read_bag(bag, WANTED)
    return {t: contents.values(t) for t in WANTED}


def trials(events: dict[str, list]) -> list[dict]:
    """One row per trial (see the module docstring)."""
    robots = events[topics.ROBOT_MOVE]
    rows = []
    for i, (t_go, robot_word) in enumerate(robots):
        t_next = robots[i + 1][0] if i + 1 < len(robots) else float("inf")
        seen = (w for t, w in events[topics.TUTOR_MOVE] if t_go - 0.5 <= t <= t_go + PAIR_WINDOW and t < t_next)
        tutor = next(seen, None)
        answer = next((w for t, w in events[topics.ANSWER] if t_go <= t < min(t_next, t_go + 2 * PAIR_WINDOW)), None)
        feedback = float(sum(r for t, r in events[topics.REWARD] if t_go <= t < t_next))
        row = {"trial": i, "t_go": round(t_go, 3), "robot_move": robot_word, "tutor_move": tutor, "answer": answer,
               "feedback": round(feedback, 4), "correct": None}  # fmt: skip
        if tutor is not None and answer is not None:
            try:
                right = rules.outcome(Move.from_word(robot_word), Move.from_word(tutor))
                row["correct"] = Outcome.from_word(answer) == right
            except ValueError:
                row["correct"] = None
        rows.append(row)
    return rows


def summarize(bag: str | Path, minutes: float | None = None) -> dict:
    """The session's summary dict."""
    events = read_events(bag)
    rows = trials(events)
    if minutes:  # trials started after the end (while the nodes were being stopped) do not count
        rows = [r for r in rows if r["t_go"] <= minutes * 60.0]
    judged = [r for r in rows if r["correct"] is not None]
    t_end = minutes * 60.0 if minutes else max((r["t_go"] for r in rows), default=0.0)
    late = [r for r in judged if r["t_go"] >= t_end - 300.0]
    out = {
        "bag": str(bag),
        "minutes": minutes,  # the session's length the trials were cut at (None: not cut)
        "trials": len(rows),
        "answered": len(judged),
        "errors": sum(1 for r in judged if not r["correct"]),
        "errors_last_5min": sum(1 for r in late if not r["correct"]),
        "answers_last_5min": len(late),
        "accuracy_last_5min": (sum(1 for r in late if r["correct"]) / len(late)) if late else None,
        "unperceived_trials": sum(1 for r in rows if r["tutor_move"] is None),
    }
    if events[topics.LEARNER_PATHWAYS]:
        final = events[topics.LEARNER_PATHWAYS][-1][1].reshape(9, 3)
        mask = rules.correct_mask()
        out["correct_pathway_mean_final"] = float(final[mask].mean())
        out["incorrect_pathway_mean_final"] = float(final[~mask].mean())
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="rps-session-summary", description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=Path)
    ap.add_argument("--out", type=Path, default=None, help="write the summary here (JSON)")
    ap.add_argument("--minutes", type=float, default=None, help="session length (for the last-5-minute figures)")
    args = ap.parse_args(argv)
    try:
        summary = summarize(args.bag, args.minutes)
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback, for a bad file
        print(f"rps-session-summary: {args.bag}: cannot read the bag ({type(exc).__name__}: {exc})", file=sys.stderr)
        return 2
    text = json.dumps(summary, indent=2)
    if args.out:
        atomic_write_bytes(args.out, (text + "\n").encode())
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
