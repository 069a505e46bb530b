"""The report's figures, as PNG bytes: skills, median rewards, hypervolume, learning curves of both phases."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd

from gim.evaluation.claims import GROUP_LABEL
from gim.evaluation.records import report_scenarios, scenario_label
from gim.skills.rewards import SKILL_NAMES

COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
    return buf.getvalue()


def skill_boxplots(skills: pd.DataFrame, column: str, title: str) -> bytes:
    plt = _plt()

    fig, ax = plt.subplots(figsize=(11, 4))
    samplers = [s for s in ("gime", "random") if s in set(skills.sampler)]
    width = 0.8 / max(1, len(samplers))
    for k, sampler in enumerate(samplers):
        data = [skills[(skills.sampler == sampler) & (skills.skill == s)][column].values for s in SKILL_NAMES]
        pos = np.arange(len(SKILL_NAMES)) + (k - (len(samplers) - 1) / 2) * width
        bp = ax.boxplot(data, positions=pos, widths=width * 0.9, patch_artist=True)
        for b in bp["boxes"]:
            b.set_facecolor(("#4c72b0", "#dd8452")[k])
        ax.plot([], [], color=("#4c72b0", "#dd8452")[k], lw=8, label="GIME" if sampler == "gime" else "random")
    ax.set_xticks(np.arange(len(SKILL_NAMES)), [s.replace("_", " ") for s in SKILL_NAMES], rotation=30, ha="right")
    ax.set_title(title)
    ax.legend()
    return _png(fig)


COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c", "#ccb974")


def group_scenarios(df: pd.DataFrame, group: str) -> list[str]:
    """The report's scenarios that have runs in ``group`` (a figure draws only these)."""
    return [s for s in report_scenarios(df) if not df[(df.scenario == s) & (df.group == group)].empty]


def median_reward_figure(df: pd.DataFrame, group: str, methods: list[str], prefs: list, labels: dict) -> bytes:
    plt = _plt()

    scens = group_scenarios(df, group)
    fig, axes = plt.subplots(len(scens), 1, figsize=(9, 3.2 * len(scens)), squeeze=False)
    for ax, scen in zip(axes[:, 0], scens, strict=True):
        for k, m in enumerate(methods):
            part = df[(df.method == m) & (df.scenario == scen) & (df.group == group)]
            if part.empty:
                continue
            med = np.array(part.medians.tolist())
            x = np.arange(med.shape[1]) + (k - (len(methods) - 1) / 2) * 0.18
            colour = COLOURS[k % len(COLOURS)]
            ax.errorbar(x, med.mean(axis=0), yerr=med.std(axis=0), fmt="o", capsize=3, color=colour, label=labels[m])
        ax.set_xticks(np.arange(len(prefs)), [f"P{i + 1}" for i in range(len(prefs))])
        ax.set_title(f"{scenario_label(scen)} ({GROUP_LABEL[group]}): mean median reward per preference, std bars")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    return _png(fig)


def hypervolume_figure(df: pd.DataFrame, group: str, methods: list[str], labels: dict) -> bytes:
    """One box per method and scenario, coloured by method, named in the legend (a method without runs in a
    scenario leaves its place empty)."""
    plt = _plt()

    scens = group_scenarios(df, group)
    fig, ax = plt.subplots(figsize=(9, 4))
    width = 0.8 / len(methods)
    for k, m in enumerate(methods):
        colour = COLOURS[k % len(COLOURS)]
        data = [df[(df.method == m) & (df.scenario == s) & (df.group == group)].hv.dropna().values for s in scens]
        pos = np.arange(len(scens)) + (k - (len(methods) - 1) / 2) * width
        drawn = [(p, d) for p, d in zip(pos, data, strict=True) if len(d)]
        if drawn:
            bp = ax.boxplot(
                [d for _, d in drawn], positions=[p for p, _ in drawn], widths=width * 0.9, patch_artist=True
            )
            for b in bp["boxes"]:
                b.set_facecolor(colour)
        ax.plot([], [], color=colour, lw=8, label=labels[m])
    ax.set_xticks(np.arange(len(scens)), [scenario_label(s) for s in scens])
    ax.set_xlim(-0.5, len(scens) - 0.5)
    ax.set_ylabel("normalised hypervolume")
    ax.set_title(f"Normalised hypervolume ({GROUP_LABEL[group]})")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _png(fig)


def _band(ax, x, curves: np.ndarray, colour: str, label: str) -> None:
    """Mean over seeds with a band of one standard deviation."""
    mean, sd = curves.mean(axis=0), curves.std(axis=0)
    ax.plot(x, mean, color=colour, lw=1.5, label=label)
    ax.fill_between(x, mean - sd, mean + sd, color=colour, alpha=0.2, lw=0)


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    """A trailing moving average (the first points average what there is)."""
    c = np.cumsum(np.insert(np.asarray(values, dtype=float), 0, 0.0))
    n = np.arange(1, len(values) + 1)
    lo = np.maximum(0, n - window)
    return (c[n] - c[lo]) / (n - lo)


def training_curves_figure(curves: pd.DataFrame, group: str, methods: list[str], labels: dict) -> bytes:
    """Phase 2: each method's training return per episode scalarised with the mean test preference (moving mean
    over 10), mean over seeds +- sd; one panel per scenario with curves in ``group`` (none drawn empty)."""
    plt = _plt()
    scens = group_scenarios(curves, group)
    fig, axes = plt.subplots(1, len(scens), figsize=(0.6 + 4.2 * len(scens), 3.4), squeeze=False)
    for ax, scen in zip(axes[0], scens, strict=True):
        for k, m in enumerate(methods):
            part = curves[(curves.method == m) & (curves.scenario == scen) & (curves.group == group)]
            if part.empty:
                continue
            table = part.pivot_table(index="seed", columns="episode", values="ret")
            table = table.dropna(axis=1)
            if table.empty:
                continue
            smooth = np.array([_smooth(r, 10) for r in table.values])
            _band(ax, table.columns.values, smooth, COLOURS[k % len(COLOURS)], f"{labels[m]} ({len(table)} seeds)")
        ax.set_title(f"{scenario_label(scen)} ({GROUP_LABEL[group]})")
        ax.set_xlabel("training episode")
        if ax is axes[0][0]:  # one label for the row: a label per panel runs into its left neighbour
            ax.set_ylabel("return at the mean test preference\n(moving mean of 10)", fontsize=8)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    return _png(fig)


def skill_curves_figure(curves: pd.DataFrame) -> bytes:
    """Phase 1: each skill's success by cycle, GIME beside random, mean over seeds +- sd."""
    plt = _plt()
    fig, axes = plt.subplots(2, 5, figsize=(15, 5.5), sharex=True, sharey=True)
    for ax, skill in zip(axes.ravel(), SKILL_NAMES, strict=True):
        for k, sampler in enumerate(("gime", "random")):
            part = curves[(curves.sampler == sampler) & (curves.skill == skill)]
            if part.empty:
                continue
            table = part.pivot_table(index="seed", columns="cycle", values="success").dropna(axis=1)
            if table.empty:
                continue
            label = "GIME" if sampler == "gime" else "random"
            _band(ax, table.columns.values, table.values, COLOURS[k], f"{label} ({len(table)} seeds)")
        ax.set_title(skill.replace("_", " "), fontsize=9)
        ax.set_ylim(-0.05, 1.05)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("cycle")
    return _png(fig)
