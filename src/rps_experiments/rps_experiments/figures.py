"""Figures of an offline experiment in the paper's style (Fig. 6A/B) plus error curves."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rps_common import rules  # noqa: E402
from rps_experiments.offline_session import SessionResult  # noqa: E402

BLUE, GREEN = "#1f4fd1", "#2ca02c"


def pathway_boxplots(ax, times: np.ndarray, correct: np.ndarray, incorrect: np.ndarray, every: float) -> None:
    """Paired box plots of correct (blue) and incorrect (green) pathways at snapshot times.

    ``correct`` is (n_times, n_correct_values), ``incorrect`` (n_times, n_incorrect_values).
    """
    pick = [i for i, t in enumerate(times) if abs(t / every - round(t / every)) < 1e-6]
    pos = np.arange(len(pick))
    width = 0.35
    props = dict(widths=width, patch_artist=True, showfliers=True, manage_ticks=False)
    for data, shift, colour in ((correct, -0.2, BLUE), (incorrect, 0.2, GREEN)):
        bp = ax.boxplot([data[i] for i in pick], positions=pos + shift, **props,
                        flierprops=dict(marker="o", markersize=2, markeredgecolor=colour))  # fmt: skip
        for box in bp["boxes"]:
            box.set(facecolor="white", edgecolor=colour)
        for part in ("whiskers", "caps", "medians"):
            for line in bp[part]:
                line.set(color=colour)
    ax.set_xticks(pos, [f"{times[i] / 60:.0f}" for i in pick])
    ax.set_xlabel("time (min)")
    ax.set_ylabel("pathway strength (mean weight)")
    ax.plot([], [], color=BLUE, label=f"correct ({correct.shape[1]})")
    ax.plot([], [], color=GREEN, label=f"incorrect ({incorrect.shape[1]})")
    ax.legend(loc="upper left")


def write_all(out: Path, results: Sequence[SessionResult], minutes: float) -> list[Path]:
    """Write fig6a_pathways.png, fig6b_modulation.png and errors.png into ``out``."""
    mask = rules.correct_mask()
    snaps = np.stack([r.pathway_snapshots for r in results])  # (runs, times, 9, 3)
    times = results[0].snapshot_times
    correct = snaps[:, :, mask].transpose(1, 0, 2).reshape(len(times), -1)
    incorrect = snaps[:, :, ~mask].transpose(1, 0, 2).reshape(len(times), -1)
    every = 300.0 if minutes > 20 else 60.0
    paths = []

    fig, ax = plt.subplots(figsize=(9, 4.5))
    pathway_boxplots(ax, times, correct, incorrect, every)
    ax.set_title(f"Pathways over {len(results)} runs of {minutes:g} min (cf. paper Fig. 6A)")
    fig.tight_layout()
    paths.append(out / "fig6a_pathways.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    res = results[0]
    t = np.arange(len(res.modulation)) * res.dt / 60.0
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.plot(t, res.modulation, lw=0.6, color="k")
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel("time (min)")
    ax.set_ylabel("modulation m(t)")
    ax.set_title(f"Modulation in run 0 (seed {res.seed}; cf. paper Fig. 6B)")
    fig.tight_layout()
    paths.append(out / "fig6b_modulation.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    errors = [r.errors for r in results]
    ax1.bar(range(len(results)), errors, color="0.4")
    ax1.axhline(np.mean(errors), color="r", lw=1, label=f"mean {np.mean(errors):.1f}")
    ax1.set_xticks(range(len(results)), [str(r.seed) for r in results], rotation=90 if len(results) > 12 else 0)
    ax1.set_xlabel("run (seed)")
    ax1.set_ylabel("errors")
    ax1.legend()
    for r in results:
        wrong = np.cumsum([not tr["correct"] for tr in r.trials])
        ax2.plot(np.arange(1, len(wrong) + 1), wrong, lw=0.9)
    ax2.set_xlabel("trial")
    ax2.set_ylabel("cumulative errors")
    fig.suptitle("Errors per run and over trials")
    fig.tight_layout()
    paths.append(out / "errors.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths
