"""Figures of ``rps-compare``: per task, its headline measure against each factor of the tutor,
one line per rule with the range over its runs as a band."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rps_experiments.compare import FACTORS, PAPER  # noqa: E402

COLOURS = {"rchp": "#1f4fd1", "hebbian": "#2ca02c", "eh": "#d62728", "td": "#7f7f7f"}
LABELS = {"delay_max": "feedback delay at most (s)", "p_missing": "p(feedback missing)",
          "p_wrong": "p(feedback wrong)"}  # fmt: skip


def write_figures(out: Path, cells: list[dict], rules: list[str], tasks: list[str]) -> list[Path]:
    """``compare_<task>.png`` for each task; returns the paths."""
    paths = []
    for task in tasks:
        task_cells = [c for c in cells if c["task"] == task]
        if not task_cells:
            continue
        measure = task_cells[0]["measure"]
        fig, axes = plt.subplots(1, len(FACTORS), figsize=(4 * len(FACTORS), 3.6), sharey=True)
        for ax, factor in zip(axes, FACTORS, strict=True):
            for rule in rules:
                points = []
                for c in task_cells:
                    if c["rule"] != rule or c["factor"] not in ("paper", factor):
                        continue
                    x = PAPER[factor] if c["factor"] == "paper" else c["value"]
                    points.append((x, c["summary"][measure]))
                points = sorted((x, s) for x, s in points if s["n"])
                if not points:
                    continue
                xs = [x for x, _ in points]
                ax.plot(xs, [s["mean"] for _, s in points], "o-", color=COLOURS.get(rule), label=rule)
                ax.fill_between(xs, [s["min"] for _, s in points], [s["max"] for _, s in points],
                                color=COLOURS.get(rule), alpha=0.15, linewidth=0)  # fmt: skip
            ax.set_xlabel(LABELS[factor])
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(measure.replace("_", " "))
        axes[0].legend()
        runs = task_cells[0]["summary"][measure]["n"]
        fig.suptitle(f"{task}: {measure.replace('_', ' ')}, mean and range over {runs} runs")
        fig.tight_layout()
        paths.append(out / f"compare_{task}.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths
