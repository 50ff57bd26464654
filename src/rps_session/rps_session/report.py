"""``rps-report BAG --out DIR``: the paper's figures for one recorded session.

Writes ``trials.csv`` (a row a trial), ``summary.json``, ``fig4a_pathways.png`` (box plots of
the correct vs incorrect pathways over time), ``fig4b_feedback.png`` (modulation and reward),
``fig5_activity.png`` (output-group activity around the actions, modulation below) and
``report.html`` showing them all.  A bag cut short is read as far as it is valid and the
report says what was missing; a file that is not a bag gets a one-line error and exit code 2.
"""

from __future__ import annotations

import argparse
import csv
import html
import json
import sys
from pathlib import Path

import numpy as np
from rps_interfaces.files import atomic_write_bytes
from tqdm import tqdm

from rps_interfaces import topics
from rps_session.bag_reader import BagReadError, read_bag
from rps_session.summary import trials as trial_rows
from rps_tutor_sim import rules

TOPICS = (topics.ROBOT_MOVE, topics.TUTOR_MOVE, topics.ANSWER, topics.REWARD, topics.LEARNER_PATHWAYS,
          topics.LEARNER_OUTPUT_ACTIVITY, topics.LEARNER_MODULATION)  # fmt: skip
TRIAL_FIELDS = ("trial", "t_go", "robot_move", "tutor_move", "answer", "correct", "feedback", "delay")
ACTIVITY_WINDOW = (-2.0, 4.0)  # s around each answer in fig5 (the paper's Fig. 5 spans a few seconds)
BLUE, GREEN = "#1f4e9c", "#2e8b3a"  # the paper's colours: correct blue, incorrect green


def add_delays(rows: list[dict], rewards: list[tuple[float, float]], answers: list[tuple[float, str]]) -> None:
    """The delay of each trial's feedback: first reward after its answer, before the next trial."""
    for i, row in enumerate(rows):
        t_next = rows[i + 1]["t_go"] if i + 1 < len(rows) else np.inf
        t_ans = next((t for t, _ in answers if row["t_go"] <= t < t_next), None)
        t_fb = next((t for t, _ in rewards if t_ans is not None and t_ans <= t < t_next), None)
        row["delay"] = round(t_fb - t_ans, 3) if t_fb is not None else None


def figures(out: Path, ev: dict) -> list[str]:
    """Draw the three figures; returns the file names written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    mask = rules.correct_mask().ravel()
    pw = ev[topics.LEARNER_PATHWAYS]
    if pw:
        times = np.array([t for t, _ in pw])
        mats = np.stack([v for _, v in pw])
        edges = np.linspace(times[0], times[-1], 11)
        idx = [int(np.argmin(np.abs(times - e))) for e in edges]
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
        ax.set_title("Pathways over the session (cf. paper Fig. 4a)")
        fig.tight_layout()
        fig.savefig(out / "fig4a_pathways.png")
        plt.close(fig)
        written.append("fig4a_pathways.png")
    mod = ev[topics.LEARNER_MODULATION]
    rew = ev[topics.REWARD]
    if mod or rew:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 4.2), dpi=110, sharex=True)
        if mod:
            a1.plot([t / 60 for t, _ in mod], [v for _, v in mod], lw=0.6, color="k")
        a1.set_ylabel("modulation m(t)")
        a1.set_title("Modulation and the tutor's touches (cf. paper Fig. 4b)")
        if rew:
            t = np.array([t for t, _ in rew]) / 60
            r = np.array([v for _, v in rew])
            a2.vlines(t, 0, r, colors=np.where(r > 0, BLUE, "#b22222"), lw=0.8)
        a2.axhline(0, color="0.5", lw=0.5)
        a2.set_ylabel("reward r(t)")
        a2.set_xlabel("time (min)")
        fig.tight_layout()
        fig.savefig(out / "fig4b_feedback.png")
        plt.close(fig)
        written.append("fig4b_feedback.png")
    act = ev[topics.LEARNER_OUTPUT_ACTIVITY]
    answers = ev[topics.ANSWER]
    if act and answers:
        ta = np.array([t for t, _ in act])
        va = np.stack([v[:3] for _, v in act])
        tm = np.array([t for t, _ in mod]) if mod else np.array([])
        vm = np.array([v for _, v in mod]) if mod else np.array([])
        grid = np.arange(ACTIVITY_WINDOW[0], ACTIVITY_WINDOW[1] + 1e-9, 0.2)
        chosen, others, mods = [], [], []
        from rps_interfaces.vocabulary import Outcome

        for t_ans, word in answers:
            try:
                a = int(Outcome.from_word(word))
            except ValueError:
                continue
            sel = np.array([np.interp(t_ans + g, ta, va[:, k]) for g in grid for k in range(3)]).reshape(len(grid), 3)
            chosen.append(sel[:, a])
            others.append(np.delete(sel, a, axis=1).mean(axis=1))
            if len(tm):
                mods.append(np.interp(t_ans + grid, tm, vm))
        if chosen:
            fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 4.4), dpi=110, sharex=True)
            a1.plot(grid, np.mean(chosen, axis=0), color=BLUE, label="performing output group")
            a1.plot(grid, np.mean(others, axis=0), color=GREEN, label="the other two")
            a1.axvline(0, color="0.5", lw=0.5)
            a1.set_ylabel("mean activity v")
            a1.legend(fontsize=8)
            a1.set_title(f"Output groups around the answer ({len(chosen)} actions; cf. paper Fig. 5)")
            if mods:
                a2.plot(grid, np.mean(mods, axis=0), color="k")
            a2.set_ylabel("modulation m")
            a2.set_xlabel("time from the answer (s)")
            fig.tight_layout()
            fig.savefig(out / "fig5_activity.png")
            plt.close(fig)
            written.append("fig5_activity.png")
    return written


def make_report(bag: Path, out: Path, quiet: bool = False) -> dict:
    """Read ``bag`` and write every report file into ``out``; returns the summary."""
    with tqdm(desc="reading bag", unit="msg", unit_scale=True, disable=quiet, leave=False) as bar:
        contents = read_bag(bag, TOPICS, bar.update)
    ev = {t: contents.values(t) for t in TOPICS}
    rows = trial_rows(ev)
    add_delays(rows, ev[topics.REWARD], ev[topics.ANSWER])
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "trials.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=TRIAL_FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in TRIAL_FIELDS})
    judged = [r for r in rows if r["correct"] is not None]
    t_end = max((r["t_go"] for r in rows), default=0.0)
    late = [r for r in judged if r["t_go"] >= t_end - 300.0]
    missing = [t for t in TOPICS if not ev[t]]
    problems = list(contents.problems) + [f"no messages on {t}" for t in missing]
    summary = {
        "bag": str(bag), "complete": contents.complete and not missing, "problems": problems,
        "trials": len(rows), "answered": len(judged), "errors": sum(1 for r in judged if not r["correct"]),
        "accuracy_last_5min": (sum(1 for r in late if r["correct"]) / len(late)) if late else None,
        "feedback_given": sum(1 for r in rows if r["feedback"]),
        "duration_s": round(t_end, 1),
    }  # fmt: skip
    if ev[topics.LEARNER_PATHWAYS]:
        final = ev[topics.LEARNER_PATHWAYS][-1][1]
        mask = rules.correct_mask().ravel()
        summary["correct_pathway_mean_final"] = float(final[mask].mean())
        summary["incorrect_pathway_mean_final"] = float(final[~mask].mean())
    figs = figures(out, ev)
    atomic_write_bytes(out / "summary.json", (json.dumps(summary, indent=2) + "\n").encode())
    atomic_write_bytes(out / "report.html", render_html(summary, rows, figs).encode())
    return summary


def render_html(summary: dict, rows: list[dict], figs: list[str]) -> str:
    """A single page: text summary, problems, figures, the trials."""
    s = summary
    acc = f"{s['accuracy_last_5min']:.0%}" if s["accuracy_last_5min"] is not None else "n/a"
    text = (f"{s['trials']} trials over {s['duration_s'] / 60:.1f} min; {s['answered']} answered; "
            f"{s['errors']} errors; {acc} right in the last 5 minutes.")  # fmt: skip
    if "correct_pathway_mean_final" in s:
        c, i = s["correct_pathway_mean_final"], s["incorrect_pathway_mean_final"]
        text += f" Final pathways: correct {c:.3f}, incorrect {i:.3f}."
    probs = "".join(f"<li>{html.escape(p)}</li>" for p in s["problems"])
    imgs = "".join(f'<figure><img src="{f}" alt="{f}"><figcaption>{f}</figcaption></figure>' for f in figs)
    head = "".join(f"<th>{k}</th>" for k in TRIAL_FIELDS)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(r.get(k)))}</td>" for k in TRIAL_FIELDS) + "</tr>" for r in rows
    )
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>rps session report</title>"
            f"<style>body{{font-family:sans-serif;max-width:60em;margin:auto}}img{{max-width:100%}}"
            f"td,th{{padding:0 .5em;font-size:90%}}</style></head><body><h1>Session report</h1>"
            f"<p>{html.escape(s['bag'])}</p><p>{html.escape(text)}</p>"
            + (f"<h2>What was missing</h2><ul>{probs}</ul>" if probs else "")
            + f"{imgs}<h2>Trials</h2><table><tr>{head}</tr>{body}</table></body></html>")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="rps-report", description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=Path, help="rosbag2 directory (or its .mcap file)")
    ap.add_argument("--out", type=Path, required=True, help="folder for the report")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    try:
        summary = make_report(args.bag, args.out, args.quiet)
    except BagReadError as exc:
        print(f"rps-report: {exc}", file=sys.stderr)
        return 2
    for p in summary["problems"]:
        print(f"rps-report: note: {p}", file=sys.stderr)
    print(f"report: {args.out / 'report.html'} ({summary['trials']} trials, {summary['errors']} errors)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
