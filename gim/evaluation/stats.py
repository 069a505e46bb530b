"""Statistics: Wilcoxon signed-rank tests paired by run seed, Holm-corrected, and improvements."""

from __future__ import annotations

import numpy as np


def holm(p_values: list[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values, in the input's order."""
    p = np.asarray(p_values, dtype=np.float64)
    m = len(p)
    order = np.argsort(p)
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted.tolist()


def percentage_improvement(ours: np.ndarray, theirs: np.ndarray) -> float:
    """100 * (mean(ours) - mean(theirs)) / |mean(theirs)| (nan when theirs averages 0)."""
    a, b = float(np.mean(ours)), float(np.mean(theirs))
    return float("nan") if b == 0 else 100.0 * (a - b) / abs(b)


def min_wilcoxon_p(n_pairs: int) -> float:
    """The smallest two-sided p-value an exact signed-rank test on ``n_pairs`` pairs can give."""
    return 2.0 / 2**n_pairs if n_pairs > 0 else 1.0


def paired_wilcoxon(ours: dict[int, float], theirs: dict[int, float]) -> dict:
    """Two-sided Wilcoxon signed-rank test on the seeds both have; p = 1 when every difference is 0."""
    from scipy.stats import wilcoxon

    seeds = sorted(set(ours) & set(theirs))
    a = np.array([ours[s] for s in seeds])
    b = np.array([theirs[s] for s in seeds])
    out = {
        "n_pairs": len(seeds),
        "mean_ours": float(a.mean()) if seeds else float("nan"),
        "mean_theirs": float(b.mean()) if seeds else float("nan"),
    }
    if len(seeds) == 0 or np.allclose(a, b):
        out.update(statistic=float("nan"), p=1.0)
    else:
        res = wilcoxon(a, b, alternative="two-sided")
        out.update(statistic=float(res.statistic), p=float(res.pvalue))
    out["improvement_pct"] = percentage_improvement(a, b) if seeds else float("nan")
    out["can_reach_005"] = min_wilcoxon_p(len(seeds)) < 0.05
    return out


def comparison_table(ours: dict[int, float], others: dict[str, dict[int, float]]) -> list[dict]:
    """GIM-MORL against each other method: Wilcoxon p, Holm-adjusted p, improvement of the means."""
    rows = [{"method": name, **paired_wilcoxon(ours, vals)} for name, vals in others.items()]
    for row, adj in zip(rows, holm([r["p"] for r in rows]), strict=True):
        row["p_holm"] = adj
    return rows
