"""Statistics: Wilcoxon signed-rank tests paired by run seed, Holm-corrected, their power, and effect sizes.

Every comparison uses the seeds both methods have (the others are named by
the caller).  The test is always the exact signed-rank distribution
(:func:`exact_signed_rank_p`), so the attainable p below is a true bound.
Beside each p-value:

- the *attainable* p: the smallest Holm-adjusted p the test could give with
  its pairs, i.e. the Holm adjustment of every test in the family reaching
  its own smallest exact p, ``2 / 2**n`` with ``n`` its non-zero differences
  (zero differences are dropped, as SciPy's default ``zero_method`` does);
  a test whose attainable p is at least 0.05 cannot be significant whatever
  its data, and a claim that rests on it is untestable;
- the paired Hodges-Lehmann difference (the median of the Walsh averages of
  the non-zero differences, the pairs the test uses) with its 95 % confidence
  interval from the signed-rank distribution (written here: SciPy has
  neither), exact unless Walsh averages tie (``hl_approximate``);
- the Vargha-Delaney A12, ``P(ours > theirs) + P(ours = theirs) / 2`` over all
  pairs of runs, from SciPy's Mann-Whitney U.
"""

from __future__ import annotations

import numpy as np

ALPHA = 0.05


def holm(p_values: list[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values, in the input's order."""
    p = np.asarray(p_values, dtype=np.float64)
    m = len(p)
    order = np.argsort(p, kind="stable")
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
    """The smallest two-sided p-value an exact signed-rank test on ``n_pairs`` non-zero pairs can give."""
    return min(1.0, 2.0 / 2**n_pairs) if n_pairs > 0 else 1.0


def paired_differences(ours: np.ndarray, theirs: np.ndarray | float) -> np.ndarray:
    """``ours - theirs``, rounded to 9 decimals: a difference of rounding error is a tie, for the test and for
    the counts beside it (wins, ties, the attainable p) alike, and Hodges-Lehmann leaves that pair out too."""
    return np.round(np.asarray(ours, dtype=np.float64) - theirs, 9)


def nonzero_pairs(differences: np.ndarray) -> int:
    return int(np.count_nonzero(np.asarray(differences, dtype=np.float64)))


def signed_rank_null_cdf(n: int) -> np.ndarray:
    """``P(T+ <= t)`` for ``t = 0 .. n(n+1)/2`` under the null (exact: subsets of ranks 1..n)."""
    total = n * (n + 1) // 2
    counts = np.zeros(total + 1)
    counts[0] = 1.0
    for r in range(1, n + 1):
        counts[r:] = counts[r:] + counts[: total + 1 - r].copy()
    return np.cumsum(counts) / 2.0**n


def exact_signed_rank_p(differences: np.ndarray) -> tuple[float, float]:
    """The two-sided exact Wilcoxon signed-rank test: ``(T+, p)``.

    Zero differences are dropped (SciPy's ``zero_method='wilcox'``); the non-zero ones are ranked by absolute
    value with mid-ranks for ties, and the null distribution of ``T+`` is that of every assignment of signs to
    those ranks (``2 ** n`` equally likely), counted exactly over doubled ranks (integers).  ``p = min(1,
    2 min(P(T+ <= t), P(T+ >= t)))``.  Never the normal approximation, which SciPy's ``method='auto'`` takes
    with ties or zeros and which can fall below the smallest p the test can give.  ``p = 1`` with no
    non-zero difference.
    """
    from scipy.stats import rankdata

    d = paired_differences(np.asarray(differences, dtype=np.float64), 0.0)
    d = d[d != 0]
    n = len(d)
    if n == 0:
        return float("nan"), 1.0
    ranks2 = np.rint(2 * rankdata(np.abs(d))).astype(np.int64)  # mid-ranks are halves: doubled, integers
    total = int(ranks2.sum())
    counts = np.zeros(total + 1)
    counts[0] = 1.0
    for r in ranks2:
        counts[r:] = counts[r:] + counts[: total + 1 - r].copy()
    probs = counts / 2.0**n
    t2 = int(ranks2[d > 0].sum())
    p = min(1.0, 2.0 * min(float(probs[: t2 + 1].sum()), float(probs[t2:].sum())))
    return t2 / 2.0, p


def hodges_lehmann(differences: np.ndarray, confidence: float = 0.95) -> tuple[float, float, float]:
    """Paired Hodges-Lehmann estimate and its exact confidence interval (nan bounds when n is too small).

    Pass the differences the test uses (the non-zero ones, :func:`paired_wilcoxon`).  The interval is exact
    when the Walsh averages are distinct; with ties among them (:func:`walsh_ties`) it is approximate."""
    d = np.asarray(differences, dtype=np.float64)
    n = len(d)
    if n == 0:
        return float("nan"), float("nan"), float("nan")
    i, j = np.triu_indices(n)
    walsh = np.sort((d[i] + d[j]) / 2.0)
    estimate = float(np.median(walsh))
    cdf = signed_rank_null_cdf(n)
    below = np.nonzero(cdf <= (1.0 - confidence) / 2.0)[0]
    if below.size == 0:  # even T+ = 0 is too likely: no interval at this confidence
        return estimate, float("nan"), float("nan")
    # k = t + 1 with t the largest rank sum of lower-tail probability <= (1 - confidence) / 2: the
    # interval runs from the k-th smallest to the k-th largest Walsh average (0-based index t)
    t = int(below[-1])
    return estimate, float(walsh[t]), float(walsh[len(walsh) - 1 - t])


def walsh_ties(differences: np.ndarray) -> bool:
    """Whether some Walsh averages of ``differences`` are equal (then the HL interval is approximate)."""
    d = np.asarray(differences, dtype=np.float64)
    i, j = np.triu_indices(len(d))
    walsh = (d[i] + d[j]) / 2.0
    return bool(len(np.unique(walsh)) < len(walsh))


def vargha_delaney_a12(ours: np.ndarray, theirs: np.ndarray) -> float:
    """``P(X > Y) + P(X = Y) / 2`` for X from ``ours``, Y from ``theirs`` (0.5: no effect)."""
    from scipy.stats import mannwhitneyu

    a, b = np.asarray(ours, dtype=np.float64), np.asarray(theirs, dtype=np.float64)
    if len(a) == 0 or len(b) == 0:
        return float("nan")
    return float(mannwhitneyu(a, b, alternative="two-sided").statistic) / (len(a) * len(b))


def paired_wilcoxon(ours: dict[int, float], theirs: dict[int, float]) -> dict:
    """Two-sided exact Wilcoxon signed-rank test on the seeds both have (:func:`exact_signed_rank_p`); p = 1
    when every difference is 0.  Hodges-Lehmann over the same non-zero differences as the test."""
    seeds = sorted(set(ours) & set(theirs))
    a = np.array([ours[s] for s in seeds])
    b = np.array([theirs[s] for s in seeds])
    d = paired_differences(a, b)
    n_nz = nonzero_pairs(d)
    out = {
        "n_pairs": len(seeds),
        "n_nonzero": n_nz,
        "seeds": seeds,
        "dropped_seeds": sorted(set(ours) ^ set(theirs)),
        "mean_ours": float(a.mean()) if seeds else float("nan"),
        "mean_theirs": float(b.mean()) if seeds else float("nan"),
        "wins": int((d > 0).sum()),
        "ties": int((d == 0).sum()),
        "losses": int((d < 0).sum()),
    }
    statistic, p = exact_signed_rank_p(d)
    out.update(statistic=statistic, p=p)
    nz = (a - b)[d != 0]  # the test's pairs, their differences unrounded (the estimate as before the rounding)
    hl, lo, hi = hodges_lehmann(nz)
    out.update(hl=hl, hl_low=lo, hl_high=hi, hl_approximate=walsh_ties(nz), a12=vargha_delaney_a12(a, b))
    out["improvement_pct"] = percentage_improvement(a, b) if seeds else float("nan")
    out["min_p"] = min_wilcoxon_p(n_nz)
    return out


def comparison_table(ours: dict[int, float], others: dict[str, dict[int, float]]) -> list[dict]:
    """One Holm family: ours against each other method; p, Holm p, attainable Holm p, effect sizes."""
    rows = [{"method": name, **paired_wilcoxon(ours, vals)} for name, vals in others.items()]
    for row, adj in zip(rows, holm([r["p"] for r in rows]), strict=True):
        row["p_holm"] = adj
    for row, adj in zip(rows, holm([r["min_p"] for r in rows]), strict=True):
        row["attainable_p"] = adj
        row["can_reach_005"] = adj < ALPHA
    return rows
