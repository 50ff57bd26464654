"""``rps-report BAG --out DIR [--minutes M]``: the paper's figures for one recorded session.

Writes, from the session's trial table (:mod:`rps_session.trial_table`):

- ``trials.csv`` (a row a trial), ``touches.csv`` (a row a touch) and ``summary.json`` (the
  same keys as ``rps-session-summary`` and ``session.sh``'s);
- ``fig4a_pathways.png``: box plots of the correct and incorrect pathways over time (Fig. 4A);
- ``fig4b_feedback.png``: the modulation m(t), and each touch as a stem of its signed total
  at its onset (Fig. 4B);
- ``fig5_closeup.png``: the three output groups' activity and m(t) over a few trials, with the
  stimulus, the answer and the touches marked (Fig. 5);
- ``fig5_average.png``: the same averaged from -2 to +8 s around every answer, rewarded and
  punished answers apart;
- ``report.html`` showing them all, with captions and the trial table.

A bag cut short is read as far as it is valid and the report says what was missing; a file
that is not a bag gets a one-line error and exit code 2.
"""

from __future__ import annotations

import html
import json
import sys
from pathlib import Path

import numpy as np
from rps_common.files import atomic_write_bytes
from rps_common.vocabulary import Outcome
from tqdm import tqdm

from rps_common import cli, rules, topics
from rps_session.bag_reader import BagReadError
from rps_session.summary import positive_minutes
from rps_session.trial_table import TRIAL_COLUMNS, SessionTable, read_session, write_touches_csv, write_trials_csv

FIGURE_TOPICS = (topics.LEARNER_OUTPUT_ACTIVITY, topics.LEARNER_MODULATION)
AVERAGE_WINDOW = (-2.0, 8.0)  # s around each answer in fig5_average: the tutor's delays reach 5 s
#   and a touch lasts about 1 s, so the touch and what follows it are inside
AVERAGE_STEP_S = 0.2  # s, the learner's step
CLOSEUP_TRIALS = 4  # consecutive trials in fig5_closeup ("a close-up" of a few actions)
BLUE, GREEN, RED = "#1f4e9c", "#2e8b3a", "#b22222"  # the paper's: correct blue, incorrect green
GROUP_COLOURS = ("#d62728", "#1f77b4", "#2ca02c")  # G_A1 (i win), G_A2 (you win), G_A3 (no one wins)
DASH = "\u2014"  # shown for a value that is not known

CAPTIONS = {
    "fig4a_pathways.png": "Pathway strengths over the session, as in the paper's Fig. 4A: the 9 pathways "
    "from a stimulus to its right answer (blue) and the 18 to a wrong one (green), as box plots at 11 "
    "times. Learning shows as the blue boxes rising above the green.",
    "fig4b_feedback.png": "The tutor's feedback, as in the paper's Fig. 4B. Top: the modulation m(t) the "
    "network received. Bottom: every touch as a stem at its onset, its height the touch's signed total "
    "reward (pressure times duration: left forearm, reward, blue, up; right forearm, punishment, red, "
    "down). Punishments early and rewards later show the rules being learnt.",
    "fig5_closeup.png": "Close-up of a few trials, as in the paper's Fig. 5. Top: the mean activity of "
    "the three output groups G_A1 (I win), G_A2 (you win) and G_A3 (no one wins). Bottom: m(t). Grey "
    "lines mark each stimulus (the tutor's move perceived), black lines the answer; shaded spans are "
    "touches. The feedback comes after the activity that chose the answer has gone.",
    "fig5_average.png": "The activity around the answer, averaged over the session's answers, rewarded "
    "(left) and punished (right) apart: the performing output group against the other two (top) and "
    "m(t) (bottom), from 2 s before to 8 s after the answer. The ticks at the bottom are the touches' "
    "onsets.",
}
COLUMN_KEY = {
    "trial": "trial number, from 0",
    "t_go": "s from the session's start to the robot's \u201cgo\u201d",
    "robot_move": "the robot's move",
    "shown_move": "the move the tutor showed (the simulated tutor's ground truth; \u2014 for a person)",
    "perceived_move": "the move the gesture node read (\u2014: none read in time)",
    "perception": "\u2713 read as shown, \u2717 misread",
    "answer": "the robot's answer",
    "correct": "the answer is right for the shown move (the perceived one when none is known)",
    "correct_for_perceived": "the answer is right for the move as the robot perceived it",
    "feedback": "signed total of the touches on this answer (left forearm +, right -)",
    "feedback_delay_s": "s from the answer to the first touch",
    "touches": "number of touches on this answer",
}


def _mean_answer_windows(table: SessionTable, grid: np.ndarray) -> dict[str, dict[str, list]]:
    """Performing-group and other-group activity and m(t) on ``grid`` around every answer that got
    touches, by the sign of its feedback."""
    act, mod = table.events[topics.LEARNER_OUTPUT_ACTIVITY], table.events[topics.LEARNER_MODULATION]
    ta = np.array([t for t, _ in act])
    va = np.stack([v[:3] for _, v in act])
    tm = np.array([t for t, _ in mod]) if mod else np.array([])
    vm = np.array([v for _, v in mod], dtype=float) if mod else np.array([])
    out = {k: {"chosen": [], "others": [], "mod": [], "onsets": []} for k in ("reward", "punishment")}
    for r in table.rows:
        t_ans = table.answer_times.get(r["trial"])
        if t_ans is None or not r["touches"] or r["feedback"] == 0:
            continue
        try:
            a = int(Outcome.from_word(r["answer"]))
        except ValueError:
            continue
        key = "reward" if r["feedback"] > 0 else "punishment"
        sel = np.stack([np.interp(t_ans + grid, ta, va[:, k]) for k in range(3)], axis=1)
        out[key]["chosen"].append(sel[:, a])
        out[key]["others"].append(np.delete(sel, a, axis=1).mean(axis=1))
        if len(tm):
            out[key]["mod"].append(np.interp(t_ans + grid, tm, vm))
        out[key]["onsets"] += [tc.onset - t_ans for tc, k in zip(table.touches, table.touch_trials, strict=True)
                               if k == r["trial"]]  # fmt: skip
    return out


def _closeup_trials(table: SessionTable) -> list[dict]:
    """CLOSEUP_TRIALS consecutive answered trials, the first run with both a reward and a
    punishment (else the last answered ones)."""
    answered = [r for r in table.rows if r["trial"] in table.answer_times]
    for i in range(max(0, len(answered) - CLOSEUP_TRIALS + 1)):
        run = answered[i : i + CLOSEUP_TRIALS]
        if any(r["feedback"] > 0 for r in run) and any(r["feedback"] < 0 for r in run):
            return run
    return answered[-CLOSEUP_TRIALS:]


def figures(out: Path, table: SessionTable) -> list[str]:
    """Draw the figures the bag has data for; returns the file names written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ev = table.events
    written = []
    mask = rules.correct_mask().ravel()
    pw = ev[topics.LEARNER_PATHWAYS]
    if pw:
        times = np.array([t for t, _ in pw])
        mats = np.stack([v for _, v in pw])
        idx = [int(np.argmin(np.abs(times - e))) for e in np.linspace(times[0], times[-1], 11)]
        fig, ax = plt.subplots(figsize=(8, 3.6), dpi=110)
        pos = np.arange(len(idx))
        b1 = ax.boxplot([mats[i][mask] for i in idx], positions=pos - 0.18, widths=0.3, patch_artist=True)
        b2 = ax.boxplot([mats[i][~mask] for i in idx], positions=pos + 0.18, widths=0.3, patch_artist=True)
        for b, c in ((b1, BLUE), (b2, GREEN)):
            for p in b["boxes"]:
                p.set_facecolor(c)
                p.set_alpha(0.7)
        ax.set_xticks(pos, [f"{times[i] / 60:.0f}" for i in idx])
        ax.set_xlabel("time (min)")
        ax.set_ylabel("pathway strength")
        ax.legend([b1["boxes"][0], b2["boxes"][0]], ["correct (9)", "incorrect (18)"], loc="upper left")
        ax.set_title("Pathways over the session (cf. paper Fig. 4A)")
        fig.tight_layout()
        fig.savefig(out / "fig4a_pathways.png")
        plt.close(fig)
        written.append("fig4a_pathways.png")
    mod = ev[topics.LEARNER_MODULATION]
    if mod or table.touches:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 4.4), dpi=110, sharex=True)
        if mod:
            a1.plot([t / 60 for t, _ in mod], [v for _, v in mod], lw=0.6, color="k")
        a1.set_ylabel("modulation m(t)")
        a1.set_title("Modulation and the tutor's touches (cf. paper Fig. 4B)")
        if table.touches:
            t = np.array([tc.onset for tc in table.touches]) / 60
            r = np.array([tc.total for tc in table.touches])
            colours = np.where(r > 0, BLUE, RED)
            a2.vlines(t, 0, r, colors=colours, lw=1.0)
            a2.scatter(t, r, c=colours, s=8, zorder=3)
        a2.axhline(0, color="0.5", lw=0.5)
        a2.set_ylabel("touch total")
        a2.set_xlabel("time (min)")
        fig.tight_layout()
        fig.savefig(out / "fig4b_feedback.png")
        plt.close(fig)
        written.append("fig4b_feedback.png")
    act = ev[topics.LEARNER_OUTPUT_ACTIVITY]
    if act and table.answer_times:
        written += _fig5(out, table, plt)
    return written


def _fig5(out: Path, table: SessionTable, plt) -> list[str]:
    ev = table.events
    written = []
    act, mod = ev[topics.LEARNER_OUTPUT_ACTIVITY], ev[topics.LEARNER_MODULATION]
    run = _closeup_trials(table)
    if run:
        t0 = run[0]["t_go"] - 2.0
        t1 = table.answer_times[run[-1]["trial"]] + AVERAGE_WINDOW[1]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 4.6), dpi=110, sharex=True, height_ratios=(2, 1))
        ta = np.array([t for t, _ in act])
        keep = (ta >= t0) & (ta <= t1)
        va = np.stack([v[:3] for _, v in act])[keep]
        for k, o in enumerate(Outcome):
            a1.plot(ta[keep], va[:, k], color=GROUP_COLOURS[k], lw=0.9, label=f"G_A{k + 1} ({o.sentence})")
        if mod:
            tm = np.array([t for t, _ in mod])
            km = (tm >= t0) & (tm <= t1)
            a2.plot(tm[km], np.array([v for _, v in mod], dtype=float)[km], color="k", lw=0.8)
        perceived = {round(t, 3) for t, _ in ev[topics.TUTOR_MOVE]}
        for r in run:
            stim = min((t for t in perceived if r["t_go"] - 0.5 <= t <= r["t_go"] + 3.0), default=None)
            t_ans = table.answer_times[r["trial"]]
            for ax in (a1, a2):
                if stim is not None:
                    ax.axvline(stim, color="0.6", lw=0.8, ls="--")
                ax.axvline(t_ans, color="k", lw=0.8)
            a1.annotate(f"{r['robot_move']}/{r['perceived_move'] or '?'}: {r['answer']}", (t_ans, 0.02),
                        xycoords=("data", "axes fraction"), fontsize=7, ha="left", va="bottom")  # fmt: skip
        for tc in table.touches:
            if tc.end >= t0 and tc.onset <= t1:
                a2.axvspan(tc.onset, tc.end, color=BLUE if tc.total > 0 else RED, alpha=0.25, lw=0)
        a1.set_ylabel("mean activity v")
        a1.legend(fontsize=7, loc="upper left", ncols=3)
        a1.set_title(f"Output groups over trials {run[0]['trial']}-{run[-1]['trial']} (cf. paper Fig. 5)")
        a2.set_ylabel("m(t)")
        a2.set_xlabel("time (s)")
        a2.set_xlim(t0, t1)
        fig.tight_layout()
        fig.savefig(out / "fig5_closeup.png")
        plt.close(fig)
        written.append("fig5_closeup.png")
    grid = np.arange(AVERAGE_WINDOW[0], AVERAGE_WINDOW[1] + 1e-9, AVERAGE_STEP_S)
    windows = _mean_answer_windows(table, grid)
    if any(w["chosen"] for w in windows.values()):
        fig, axes = plt.subplots(2, 2, figsize=(9, 4.6), dpi=110, sharex=True, sharey="row", height_ratios=(2, 1))
        for col, key in enumerate(("reward", "punishment")):
            w = windows[key]
            a1, a2 = axes[0, col], axes[1, col]
            a1.set_title(f"{key}: {len(w['chosen'])} answers")
            if w["chosen"]:
                a1.plot(grid, np.mean(w["chosen"], axis=0), color=BLUE, label="performing output group")
                a1.plot(grid, np.mean(w["others"], axis=0), color=GREEN, label="the other two")
                if w["mod"]:
                    a2.plot(grid, np.mean(w["mod"], axis=0), color="k")
                a2.plot(w["onsets"], np.zeros(len(w["onsets"])), "|", color=BLUE if key == "reward" else RED, ms=8)
            for ax in (a1, a2):
                ax.axvline(0, color="0.5", lw=0.5)
            a2.set_xlabel("time from the answer (s)")
        axes[0, 0].set_ylabel("mean activity v")
        axes[1, 0].set_ylabel("m(t)")
        axes[0, 0].legend(fontsize=7)
        fig.suptitle("Output groups around the answer (cf. paper Fig. 5)")
        fig.tight_layout()
        fig.savefig(out / "fig5_average.png")
        plt.close(fig)
        written.append("fig5_average.png")
    return written


def make_report(bag: Path, out: Path, quiet: bool = False, minutes: float | None = None) -> dict:
    """Read ``bag`` and write every report file into ``out``; returns the summary."""
    with tqdm(desc="reading bag", unit="msg", unit_scale=True, disable=quiet, leave=False) as bar:
        table = read_session(bag, minutes, FIGURE_TOPICS, bar.update)
    out.mkdir(parents=True, exist_ok=True)
    write_trials_csv(out / "trials.csv", table.rows)
    write_touches_csv(out / "touches.csv", table)
    figs = figures(out, table)
    atomic_write_bytes(out / "summary.json", (json.dumps(table.summary, indent=2) + "\n").encode())
    atomic_write_bytes(out / "report.html", render_html(table.summary, table.rows, figs).encode())
    return table.summary


def _cell(value: object) -> str:
    if value is None or value == "":
        return DASH
    if isinstance(value, bool):
        return "yes" if value else "no"
    return html.escape(str(value))


def _perception(row: dict) -> str:
    if row["shown_move"] is None or row["perceived_move"] is None:
        return DASH
    return "\u2713" if row["shown_move"] == row["perceived_move"] else "\u2717"


def summary_text(s: dict) -> str:
    """The summary in sentences."""
    acc = f"{s['accuracy_last_5min']:.0%}" if s["accuracy_last_5min"] is not None else DASH
    text = (f"{s['trials']} trials over {s['duration_s'] / 60:.1f} min; {s['answered']} answered; "
            f"{s['errors']} errors; {acc} right in the last 5 minutes.")  # fmt: skip
    if s["ground_truth"] == "unknown":
        text += " The moves shown are not known (a person played): answers are judged by the moves perceived."
    else:
        pa = s["perception_accuracy"]
        text += (f" Errors are judged against the moves the tutor showed; against the moves as perceived there "
                 f"were {s['errors_for_perceived']}. Perception read "
                 f"{pa:.0%} of the shown moves right." if isinstance(pa, float) else "")  # fmt: skip
        if s["verdict_changed_by_perception"]:
            text += " A misread move changed the verdict in trials " + ", ".join(
                str(t) for t in s["verdict_changed_by_perception"]) + "."  # fmt: skip
    text += (f" {s['touches']} touches; {s['answered_with_touch']} of the {s['answered']} answers got one or "
             f"more.")  # fmt: skip
    if "correct_pathway_mean_final" in s:
        c, i = s["correct_pathway_mean_final"], s["incorrect_pathway_mean_final"]
        text += f" Final pathways: correct {c:.3f}, incorrect {i:.3f}."
    return text


def render_html(summary: dict, rows: list[dict], figs: list[str]) -> str:
    """A single page: the summary, problems, the figures with captions, the trial table and its key."""
    s = summary
    probs = "".join(f"<li>{html.escape(p)}</li>" for p in s["problems"])
    imgs = "".join(f'<figure><img src="{f}" alt="{f}"><figcaption>{html.escape(CAPTIONS[f])}</figcaption></figure>'
                   for f in figs)  # fmt: skip
    columns = list(TRIAL_COLUMNS)
    columns.insert(columns.index("perceived_move") + 1, "perception")
    head = "".join(f"<th>{k}</th>" for k in columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{_perception(r) if k == 'perception' else _cell(r.get(k))}</td>" for k in columns)
        + "</tr>" for r in rows)  # fmt: skip
    key = "".join(f"<dt>{k}</dt><dd>{html.escape(COLUMN_KEY[k])}</dd>" for k in columns)
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>rps session report</title>"
            f"<style>body{{font-family:sans-serif;max-width:64em;margin:auto}}img{{max-width:100%}}"
            f"td,th{{padding:0 .5em;font-size:90%}}dt{{font-weight:bold;float:left;clear:left;width:12em}}"
            f"dd{{margin-left:13em}}figcaption{{font-size:90%;color:#333}}</style></head><body>"
            f"<h1>Session report</h1><p>{html.escape(s['bag'])}</p><p>{html.escape(summary_text(s))}</p>"
            + (f"<h2>What was missing</h2><ul>{probs}</ul>" if probs else "")
            + f"{imgs}<h2>Trials</h2><table><tr>{head}</tr>{body}</table>"
            f"<h2>Key to the columns</h2><dl>{key}</dl></body></html>")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = cli.Parser(prog="rps-report", description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=cli.existing, help="rosbag2 directory (or its .mcap file)")
    ap.add_argument("--out", type=cli.out_dir, required=True, help="folder for the report")
    ap.add_argument("--minutes", type=positive_minutes, default=None, help="session length (as rps-session-summary)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    try:
        summary = make_report(args.bag, args.out, args.quiet, args.minutes)
    except BagReadError as exc:
        print(f"rps-report: {exc}", file=sys.stderr)
        return 2
    for p in summary["problems"]:
        print(f"rps-report: note: {p}", file=sys.stderr)
    print(f"report: {args.out / 'report.html'} ({summary['trials']} trials, {summary['errors']} errors)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
