"""A session's trial table and summary, read from its bag (evaluation code: it may know the rules).

One table for ``session.sh``'s ``summary.json``, ``rps-session-summary`` and ``rps-report``.
A trial starts at a ``/rps/robot_move`` and lasts until the next.  Its columns
(:data:`TRIAL_COLUMNS`, documented in docs/session_data.md):

- ``shown_move``: what the simulated tutor showed (``/tutor_sim/shown_move``); None for a person;
- ``perceived_move``: what the gesture node read (``/rps/tutor_move``, within ``PAIR_WINDOW``);
- ``correct``: the answer is right for the robot's move and the shown move where one is known,
  else for the perceived move; ``correct_for_perceived``: right for the perceived move;
- ``feedback``, ``feedback_delay_s``, ``touches``: the touches that belong to this trial's answer
  (:mod:`rps_session.touches`), their signed total and the first one's onset after the answer.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from rps_common.protocol import PAIR_WINDOW
from rps_common.vocabulary import Move, Outcome

from rps_common import rules, topics
from rps_session.bag_reader import read_bag
from rps_session.touches import Touch, latest_before, skin_touches, touch_episodes

GROUND_TRUTH_TOPICS = (topics.TUTOR_SIM_SHOWN_MOVE, topics.TUTOR_SIM_JUDGEMENT)  # a person's session has none
TABLE_TOPICS = (topics.ROBOT_MOVE, topics.TUTOR_MOVE, topics.ANSWER, topics.REWARD, topics.TUTOR_SIM_SHOWN_MOVE,
                topics.TUTOR_SIM_JUDGEMENT, topics.LEARNER_PATHWAYS, topics.SKIN_LEFT_FOREARM,
                topics.SKIN_RIGHT_FOREARM)  # fmt: skip
OPTIONAL_TOPICS = (*GROUND_TRUTH_TOPICS, topics.SKIN_LEFT_FOREARM, topics.SKIN_RIGHT_FOREARM)  # a --from-bag
#   re-run replays the rewards, not the skin: its touches come from the rewards alone
TRIAL_COLUMNS = ("trial", "t_go", "robot_move", "shown_move", "perceived_move", "answer", "correct",
                 "correct_for_perceived", "feedback", "feedback_delay_s", "touches")  # fmt: skip
TOUCH_COLUMNS = ("touch", "trial", "side", "onset_s", "delay_s", "length_s", "total", "samples")
MOVE_LEAD_S = 0.5  # s a move may be stamped before its trial's robot move: the tutor and the
#   gesture node hear "go" when the game driver does, and their messages can reach the recorder first
LAST_MINUTES = 5.0  # the paper's "last 5 minutes" of a session
UNKNOWN = "unknown"  # a figure that needs the shown moves, in a session that has none


@dataclass
class SessionTable:
    """Everything the summary and the report say about one session."""

    rows: list[dict]  # one per trial, keys TRIAL_COLUMNS
    touches: list[Touch]
    touch_trials: list[int | None]  # the trial each touch belongs to (None: before any answer)
    judgements: list[tuple[float, dict]]  # the simulated tutor's, decoded
    summary: dict
    events: dict[str, list[tuple[float, object]]]  # topic -> [(t, value)] of every topic read
    answer_times: dict[int, float]  # trial -> s when its answer came
    problems: list[str] = field(default_factory=list)


def verdict(robot: str | None, other: str | None, answer: str | None) -> bool | None:
    """The answer is right for the two moves (Table I); None when one is missing or unreadable."""
    if robot is None or other is None or answer is None:
        return None
    try:
        return Outcome.from_word(answer) == rules.outcome(Move.from_word(robot), Move.from_word(other))
    except ValueError:
        return None


def _first(events: list[tuple[float, object]], lo: float, hi: float) -> tuple[float, object] | None:
    return next(((t, v) for t, v in events if lo <= t < hi), None)


def build_rows(events: dict[str, list]) -> tuple[list[dict], list[Touch], list[int | None]]:
    """The trial rows, the touches and each touch's trial (see the module docstring)."""
    robots = events[topics.ROBOT_MOVE]
    rows, answer_times, answer_trial = [], [], []
    for i, (t_go, robot) in enumerate(robots):
        t_next = robots[i + 1][0] if i + 1 < len(robots) else float("inf")
        perceived = _first(events[topics.TUTOR_MOVE], t_go - MOVE_LEAD_S, min(t_go + PAIR_WINDOW, t_next))
        shown = _first(events[topics.TUTOR_SIM_SHOWN_MOVE], t_go - MOVE_LEAD_S, t_next - MOVE_LEAD_S)
        answer = _first(events[topics.ANSWER], t_go, min(t_next, t_go + 2 * PAIR_WINDOW))
        row = {"trial": i, "t_go": round(t_go, 3), "robot_move": robot, "shown_move": shown and shown[1],
               "perceived_move": perceived and perceived[1], "answer": answer and answer[1],
               "correct": None, "correct_for_perceived": None, "feedback": 0.0, "feedback_delay_s": None,
               "touches": 0, "_t_answer": answer and answer[0]}  # fmt: skip
        row["correct_for_perceived"] = verdict(robot, row["perceived_move"], row["answer"])
        row["correct"] = verdict(robot, row["shown_move"], row["answer"]) if shown else row["correct_for_perceived"]
        if answer:
            answer_times.append(answer[0])
            answer_trial.append(i)
        rows.append(row)
    skin = {"left": events[topics.SKIN_LEFT_FOREARM], "right": events[topics.SKIN_RIGHT_FOREARM]}
    if skin["left"] or skin["right"]:
        touches = skin_touches(skin, events[topics.REWARD])
    else:
        touches = touch_episodes(events[topics.REWARD])
    touch_trials: list[int | None] = []
    for touch in touches:
        k = latest_before(answer_times, touch.onset)
        trial = answer_trial[k] if k is not None else None
        touch_trials.append(trial)
        if trial is not None:
            row = rows[trial]
            row["feedback"] += touch.total
            row["touches"] += 1
            if row["feedback_delay_s"] is None:
                row["feedback_delay_s"] = round(touch.onset - row["_t_answer"], 3)
    for row in rows:
        row["feedback"] = round(row["feedback"], 4)
    return rows, touches, touch_trials


def _judgements(events: list[tuple[float, object]], problems: list[str]) -> list[tuple[float, dict]]:
    out = []
    for t, text in events:
        try:
            value = json.loads(str(text))
            if not isinstance(value, dict):
                raise ValueError("not a JSON object")
            out.append((t, value))
        except ValueError as exc:
            problems.append(f"{topics.TUTOR_SIM_JUDGEMENT} at t = {t:.2f} s unreadable ({exc})")
    return out


def bag_bytes(bag: str | Path) -> int:
    """Bytes the bag takes on disk (its directory, or the one file)."""
    p = Path(bag)
    return sum(f.stat().st_size for f in p.rglob("*") if f.is_file()) if p.is_dir() else p.stat().st_size


def summarize_rows(rows: list[dict], touches: list[Touch], touch_trials: list[int | None],
                   judgements: list[tuple[float, dict]], minutes: float | None) -> dict:  # fmt: skip
    """The summary figures of a (cut) trial table; see docs/session_data.md for each key."""
    known = any(r["shown_move"] is not None for r in rows) or bool(judgements)
    judged = [r for r in rows if r["correct"] is not None]
    t_end = minutes * 60.0 if minutes else max((r["t_go"] for r in rows), default=0.0)
    late = [r for r in judged if r["t_go"] >= t_end - LAST_MINUTES * 60.0]
    with_both = [r for r in rows if r["shown_move"] is not None and r["perceived_move"] is not None]
    changed = [r["trial"] for r in judged if r["correct_for_perceived"] is not None
               and r["correct"] != r["correct_for_perceived"]]  # fmt: skip
    decisions = {d: sum(1 for _, j in judgements if j.get("decision") == d) for d in ("give", "forget", "err")}
    return {
        "ground_truth": "simulated tutor" if known else UNKNOWN,
        "trials": len(rows),
        "answered": len(judged),
        "errors": sum(1 for r in judged if not r["correct"]),
        "errors_for_perceived": sum(1 for r in rows if r["correct_for_perceived"] is False),
        "verdict_changed_by_perception": changed,
        "perception_accuracy": (
            sum(1 for r in with_both if r["shown_move"] == r["perceived_move"]) / len(with_both)
            if with_both
            else UNKNOWN
        ),  # fmt: skip
        "misperceived_trials": [r["trial"] for r in with_both if r["shown_move"] != r["perceived_move"]],
        "unperceived_trials": sum(1 for r in rows if r["perceived_move"] is None),
        "errors_last_5min": sum(1 for r in late if not r["correct"]),
        "answers_last_5min": len(late),
        "accuracy_last_5min": (sum(1 for r in late if r["correct"]) / len(late)) if late else None,
        "touches": len(touches),
        "touches_before_any_answer": sum(1 for k in touch_trials if k is None),
        "answered_with_touch": sum(1 for r in judged if r["touches"]),
        "answered_with_several_touches": sum(1 for r in judged if r["touches"] > 1),
        "tutor_decisions": decisions if judgements else UNKNOWN,
    }


def read_session(bag: str | Path, minutes: float | None = None, extra_topics: Iterable[str] = (),
                 progress: Callable[[int], object] | None = None) -> SessionTable:  # fmt: skip
    """Read ``bag`` (the table's topics and ``extra_topics``) and build its table and summary.
    ``minutes``: the session's length; trials started after it (while the nodes were being
    stopped) are left out."""
    wanted = tuple(dict.fromkeys((*TABLE_TOPICS, *extra_topics)))
    contents = read_bag(bag, wanted, progress)
    events = {t: contents.values(t) for t in wanted}
    problems = list(contents.problems)
    rows, touches, touch_trials = build_rows(events)
    if minutes:
        keep = {r["trial"] for r in rows if r["t_go"] <= minutes * 60.0}
        rows = [r for r in rows if r["trial"] in keep]
        pairs = [(tc, k) for tc, k in zip(touches, touch_trials, strict=True) if k is None or k in keep]
        touches, touch_trials = [p[0] for p in pairs], [p[1] for p in pairs]
    judgements = _judgements(events[topics.TUTOR_SIM_JUDGEMENT], problems)
    missing = [t for t in wanted if not events[t] and t not in OPTIONAL_TOPICS]
    problems += [f"no messages on {t}" for t in missing]
    summary = {"bag": str(bag), "bag_bytes": bag_bytes(bag), "minutes": minutes,
               "duration_s": round(max((r["t_go"] for r in rows), default=0.0), 1),
               "complete": contents.complete and not missing, "problems": problems}  # fmt: skip
    summary.update(summarize_rows(rows, touches, touch_trials, judgements, minutes))
    pathways = events[topics.LEARNER_PATHWAYS]
    if pathways:
        final = pathways[-1][1].reshape(9, 3)
        mask = rules.correct_mask()
        summary["correct_pathway_mean_final"] = float(final[mask].mean())
        summary["incorrect_pathway_mean_final"] = float(final[~mask].mean())
    answer_times = {r["trial"]: r.pop("_t_answer") for r in rows if r["_t_answer"] is not None}
    for r in rows:
        r.pop("_t_answer", None)
    return SessionTable(rows, touches, touch_trials, judgements, summary, events, answer_times, problems)


def write_trials_csv(path: Path, rows: list[dict]) -> None:
    """``trials.csv``: one row a trial, columns :data:`TRIAL_COLUMNS` (empty: not known)."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=TRIAL_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: "" if r.get(k) is None else r[k] for k in TRIAL_COLUMNS})


def touch_records(table: SessionTable) -> list[dict]:
    """One dict a touch, keys :data:`TOUCH_COLUMNS` (``delay_s``: its onset after its answer)."""
    out = []
    for i, (touch, k) in enumerate(zip(table.touches, table.touch_trials, strict=True)):
        delay = round(touch.onset - table.answer_times[k], 3) if k is not None else None
        out.append(
            {
                "touch": i,
                "trial": k,
                "side": touch.side,
                "onset_s": round(touch.onset, 3),
                "delay_s": delay,
                "length_s": round(touch.length, 3),
                "total": round(touch.total, 4),
                "samples": touch.samples,
            }
        )
    return out


def write_touches_csv(path: Path, table: SessionTable) -> None:
    """``touches.csv``: one row a touch, columns :data:`TOUCH_COLUMNS`."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=TOUCH_COLUMNS)
        w.writeheader()
        for rec in touch_records(table):
            w.writerow({k: "" if rec[k] is None else rec[k] for k in TOUCH_COLUMNS})
