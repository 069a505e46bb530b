"""Verdicts on claims, as pure functions over tables of per-seed results.

Every claim gets exactly one verdict:

- ``reproduced``: the direction the paper states, and the significance where
  the paper states significance (Holm p < 0.05);
- ``contradicted``: the opposite direction, significant;
- ``not reproduced``: testable, but not significant, or the direction differs
  without significance;
- ``untestable``, with its reason: runs are missing; a method in the claim did
  not beat the floors there (it learned nothing, so a ranking says nothing);
  the attainable p (:mod:`gim.evaluation.stats`) is at least 0.05; the
  quantity is degenerate (every value 0).

A method *learned* in a scenario and group if it beats both floors with Holm
p < 0.05 (a family of two tests), or, when that test is untestable (its
attainable p is at least 0.05), on at least 80 % of the seeds against each.

Percentages are printed only where the denominator means something
(:func:`percentage`); the scale-free figure beside them is the difference
divided by the scenario's reward range (:func:`reward_range`).  A claim's
stated magnitude ("by 57 % on average") is reported beside the verdict,
which rests on direction and significance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gim.evaluation.stats import ALPHA, comparison_table, paired_wilcoxon

REPRODUCED, CONTRADICTED, NOT_REPRODUCED, UNTESTABLE = "reproduced", "contradicted", "not reproduced", "untestable"
LEARNED_SHARE = 0.8  # seeds ahead of each floor, when the floor test itself cannot reach significance
RANGE_SHARE = 0.1  # a reward sum's percentage needs a comparator mean of at least this share of the range


@dataclass
class Verdict:
    verdict: str
    reason: str

    def __str__(self) -> str:
        return self.verdict if not self.reason else f"{self.verdict} ({self.reason})"


def learned(ours: dict[int, float], floors: dict[str, dict[int, float]]) -> tuple[bool | None, str]:
    """Did a method beat every floor on the same seeds?  None when a floor's runs are missing."""
    absent = [f for f, v in floors.items() if not v]
    if not floors or absent or not ours:
        return None, "floor runs missing" + (f": {', '.join(absent)}" if absent else "")
    rows = comparison_table(ours, floors)
    if all(r["can_reach_005"] for r in rows):
        ok = all(r["p_holm"] < ALPHA and r["hl"] > 0 for r in rows)
        worst = max(r["p_holm"] for r in rows)
        return ok, f"Holm p {worst:.3f} against the floors"
    shares = [r["wins"] / r["n_pairs"] if r["n_pairs"] else 0.0 for r in rows]
    ok = all(s >= LEARNED_SHARE for s in shares)
    worst = min(shares)
    return ok, (
        f"ahead of the weaker floor on {worst:.0%} of the seeds ({'at least' if ok else 'under'} 80 %; "
        "the floor test cannot reach p < 0.05)"
    )


def reward_range(method_means: dict[str, float], floor_means: dict[str, float]) -> float:
    """From the best floor to the best observed mean (nan when there is no floor or the range is empty)."""
    vals = [v for v in [*method_means.values(), *floor_means.values()] if np.isfinite(v)]
    floors = [v for v in floor_means.values() if np.isfinite(v)]
    if not floors or not vals:
        return float("nan")
    r = max(vals) - max(floors)
    return float(r) if r > 0 else float("nan")


def percentage(ours_mean: float, theirs_mean: float, kind: str, span: float = float("nan")) -> tuple[float, str]:
    """``100 (ours - theirs) / theirs`` where its denominator means something, else (nan, why).

    ``kind``: ``hv`` (a ratio scale: needs theirs > 0) or ``reward`` (needs
    theirs > 0 and at least 10 % of the scenario's reward range ``span``).
    """
    if not (np.isfinite(ours_mean) and np.isfinite(theirs_mean)):
        return float("nan"), "runs missing"
    if theirs_mean <= 0:
        return float("nan"), f"the comparator's mean {theirs_mean:.3g} is not positive"
    if kind == "reward":
        if not np.isfinite(span):
            return float("nan"), "no reward range (floors missing or no method above them)"
        if theirs_mean < RANGE_SHARE * span:
            return float("nan"), f"the comparator's mean {theirs_mean:.3g} is under 10 % of the range {span:.3g}"
    return 100.0 * (ours_mean - theirs_mean) / theirs_mean, ""


def scale_free(ours_mean: float, theirs_mean: float, span: float) -> float:
    """The difference of means as a share of the reward range (nan without a range)."""
    return float((ours_mean - theirs_mean) / span) if np.isfinite(span) and span > 0 else float("nan")


def _precheck(missing: list[str], not_learned: list[str]) -> Verdict | None:
    if missing:
        return Verdict(UNTESTABLE, "runs missing: " + "; ".join(missing))
    if not_learned:
        return Verdict(UNTESTABLE, f"{', '.join(not_learned)} did not beat the floors")
    return None


def significance_verdict(rows: list[dict], missing: list[str] = (), not_learned: list[str] = ()) -> Verdict:
    """ "Ours significantly better than each of ``rows``' methods" (one Holm family), its verdict.

    A comparator significantly better contradicts the claim whatever else holds (checked right after missing
    runs); otherwise a method that did not beat the floors, or a test that cannot reach 0.05, makes it untestable.
    """
    pre = _precheck(list(missing), [])
    if pre:
        return pre
    if not rows:
        return Verdict(UNTESTABLE, "runs missing: no comparator")
    against = [r for r in rows if r["p_holm"] < ALPHA and r["hl"] < 0]
    if against:
        return Verdict(CONTRADICTED, f"{', '.join(r['method'] for r in against)} significantly better")
    pre = _precheck([], list(not_learned))
    if pre:
        return pre
    if all(r["n_nonzero"] == 0 for r in rows):
        return Verdict(UNTESTABLE, "every difference is 0 (a degenerate quantity)")
    stuck = [r for r in rows if not r["can_reach_005"]]
    if stuck:
        worst = max(r["attainable_p"] for r in stuck)
        n = min(r["n_nonzero"] for r in stuck)
        return Verdict(UNTESTABLE, f"attainable Holm p {worst:.3f} >= 0.05 ({n} non-zero pairs)")
    if all(r["p_holm"] < ALPHA and r["hl"] > 0 for r in rows):
        return Verdict(REPRODUCED, f"Holm p <= {max(r['p_holm'] for r in rows):.3f} against all")
    weak = [f"{r['method']} (Holm p {r['p_holm']:.3f})" for r in rows if not (r["p_holm"] < ALPHA and r["hl"] > 0)]
    return Verdict(NOT_REPRODUCED, "not significantly better than " + ", ".join(weak))


def direction_verdict(
    holds: bool, opposite: dict | None, missing: list[str] = (), not_learned: list[str] = ()
) -> Verdict:
    """A claim of direction only; ``opposite`` is the Wilcoxon row of the comparison that would contradict it
    (a significant opposite contradicts the claim even where a method did not beat the floors)."""
    pre = _precheck(list(missing), [])
    if pre:
        return pre
    if not holds and opposite is not None and opposite["p"] < ALPHA and opposite["hl"] < 0:
        return Verdict(CONTRADICTED, f"the opposite, p {opposite['p']:.3f}")
    pre = _precheck([], list(not_learned))
    if pre:
        return pre
    if holds:
        return Verdict(REPRODUCED, "direction as stated (no significance stated)")
    return Verdict(NOT_REPRODUCED, "direction differs, not significantly")


def ranking_top2_verdict(
    means: dict[str, float],
    per_seed: dict[str, dict[int, float]],
    expected: set[str],
    missing: list[str] = (),
    not_learned: list[str] = (),
) -> tuple[Verdict, list[str]]:
    """ "The methods ``expected`` have the two highest means": its verdict and the measured top two.

    Contradicted when the best method outside ``expected`` is significantly above the weaker of ``expected``.
    """
    pre = _precheck(list(missing), [])
    ranking = sorted(means, key=lambda m: -means[m])
    if pre:
        return pre, ranking[:2]
    holds = set(ranking[:2]) == expected
    if not holds:
        outside = [m for m in ranking if m not in expected]
        weaker = min(expected, key=lambda m: means[m])
        row = paired_wilcoxon(per_seed[weaker], per_seed[outside[0]])  # weaker - best outside
        if row["p"] < ALPHA and row["hl"] < 0:
            why = f"{outside[0]} significantly above {weaker}, p {row['p']:.3f}"
            return Verdict(CONTRADICTED, why), ranking[:2]
    pre = _precheck([], list(not_learned))
    if pre:
        return pre, ranking[:2]
    if holds:
        return Verdict(REPRODUCED, "direction as stated (no significance stated)"), ranking[:2]
    return Verdict(NOT_REPRODUCED, "another order, not significantly"), ranking[:2]


def skills_verdict(gime: dict[str, float], random: dict[str, float], rows: dict[str, dict]) -> Verdict:
    """ "GIME outperforms random sampling on every skill": ties at the ceiling (both 1.00) are ties.

    ``gime``/``random``: mean success per skill; ``rows``: per-skill Wilcoxon rows (Holm over the skills).
    """
    if not gime or not random:
        return Verdict(UNTESTABLE, "runs missing: a sampler has no runs")
    ceiling = [s for s in gime if gime[s] >= 1.0 and random.get(s, np.nan) >= 1.0]
    rest = [s for s in gime if s not in ceiling]
    if not rest:
        return Verdict(UNTESTABLE, "both samplers at 1.00 on every skill (ties at the ceiling)")
    against = [s for s in rest if rows[s]["p_holm"] < ALPHA and rows[s]["hl"] < 0]
    if against:
        return Verdict(CONTRADICTED, f"random significantly better on {', '.join(against)}")
    behind = [s for s in rest if not gime[s] > random[s]]
    tie_note = f"; {len(ceiling)} tied at the ceiling" if ceiling else ""
    if not behind:
        return Verdict(REPRODUCED, f"GIME higher on all {len(rest)} skills below the ceiling{tie_note}")
    return Verdict(NOT_REPRODUCED, f"GIME not higher on {', '.join(behind)}{tie_note}")
