"""Verdicts on claims, as pure functions over tables of per-seed results.

Every claim gets exactly one verdict:

- ``reproduced``: the direction the paper states, and the significance where
  the paper states significance (Holm p < 0.05);
- ``contradicted``: the opposite direction, significant;
- ``not reproduced``: testable, but not significant, or the direction differs
  without significance;
- ``untestable``, with its reason: runs are missing; neither method of a
  comparison beat the floors there (they learned nothing, so their order says nothing);
  the attainable p (:mod:`gim.stats`) is at least 0.05; the
  quantity is degenerate (every value 0).

A method *learned* in a scenario and group if it beats both floors with Holm
p < 0.05 (a family of two tests); where that test cannot reach 0.05 it is
untestable (not known to have learned).  A pairwise comparison is untestable
for that reason only when neither of its two methods learned; when one did
not, the verdict is computed and its reason names it.  Contradicted, and
every direction and ranking judgment, use the Holm-adjusted p.

Percentages are printed only where the denominator means something
(:func:`percentage`); the scale-free figure beside them is the difference
divided by the scenario's reward range (:func:`reward_range`).  A claim's
stated magnitude ("by 57 % on average") is reported beside the verdict,
which rests on direction and significance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gim.stats import ALPHA, comparison_table

REPRODUCED, CONTRADICTED, NOT_REPRODUCED, UNTESTABLE = "reproduced", "contradicted", "not reproduced", "untestable"
RANGE_SHARE = 0.1  # a reward sum's percentage needs a comparator mean of at least this share of the range


@dataclass
class Verdict:
    verdict: str
    reason: str

    def __str__(self) -> str:
        return self.verdict if not self.reason else f"{self.verdict} ({self.reason})"


FLOOR_MISSING = "floor runs missing"


def learned(ours: dict[int, float], floors: dict[str, dict[int, float]]) -> tuple[bool | None, str]:
    """Did a method beat every floor on the same seeds (Holm p < 0.05 over the floors, each difference positive)?

    None, with the reason, when a floor's runs are missing (the reason starts with :data:`FLOOR_MISSING`) or
    when the floor test cannot reach 0.05 with these pairs ("untestable (attainable p ...)").
    """
    absent = [f for f, v in floors.items() if not v]
    if not floors or absent or not ours:
        return None, FLOOR_MISSING + (f": {', '.join(absent)}" if absent else "")
    rows = comparison_table(ours, floors)
    if not all(r["can_reach_005"] for r in rows):
        worst = max(r["attainable_p"] for r in rows)
        return None, f"untestable (attainable p {worst:.3f} against the floors)"
    ok = all(r["p_holm"] < ALPHA and r["hl"] > 0 for r in rows)
    worst = max(r["p_holm"] for r in rows)
    return ok, f"Holm p {worst:.3f} against the floors"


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


def pair_gate(a: str, b: str, status: dict[str, bool | None]) -> tuple[bool, str]:
    """The learned gate of one pairwise comparison: untestable (True, why) only when neither method is known to
    have beaten the floors; otherwise (False, a note naming the one that did not, or "")."""
    bad = [m for m in (a, b) if status.get(m) is not True]
    if len(bad) == 2:
        return True, f"neither {a} nor {b} beat the floors"
    return False, (f"{bad[0]} did not beat the floors" if bad else "")


def _label(row: dict) -> str:
    return str(row.get("label", row["method"]))


def pairs_verdict(
    rows: list[dict], missing: list[str] = (), gated: dict[str, str] | None = None, notes: list[str] = ()
) -> Verdict:
    """The verdict of a claim that every pair in ``rows`` goes the stated way, significantly (Holm p < 0.05 within
    the rows' family, Hodges-Lehmann > 0: each row is oriented "stated-better minus stated-worse").

    In order: runs missing -> untestable; a testable pair significantly the other way -> contradicted; a testable
    pair that can reach 0.05 and is not significant the stated way -> not reproduced; a gated pair (neither
    method beat the floors: ``gated`` maps its label to the reason) or one whose attainable p is at least 0.05
    -> untestable; else reproduced.  ``notes`` (a method that did not beat the floors) go into the reason.
    """
    gated = dict(gated or {})
    if missing:
        return Verdict(UNTESTABLE, "runs missing: " + "; ".join(missing))
    if not rows:
        return Verdict(UNTESTABLE, "runs missing: no comparator")
    note = ("; " + "; ".join(dict.fromkeys(n for n in notes if n))) if any(notes) else ""
    testable = [r for r in rows if _label(r) not in gated]
    against = [r for r in testable if r["p_holm"] < ALPHA and r["hl"] < 0]
    if against:
        return Verdict(
            CONTRADICTED,
            ", ".join(f"{_label(r)} significantly the other way (Holm p {r['p_holm']:.3f})" for r in against) + note,
        )
    weak = [r for r in testable if r["can_reach_005"] and not (r["p_holm"] < ALPHA and r["hl"] > 0)]
    if weak:
        return Verdict(
            NOT_REPRODUCED,
            "not significantly the stated way: "
            + ", ".join(f"{_label(r)} (Holm p {r['p_holm']:.3f})" for r in weak)
            + note,
        )
    if gated:
        return Verdict(UNTESTABLE, "; ".join(dict.fromkeys(gated.values())))
    if all(r["n_nonzero"] == 0 for r in rows):
        return Verdict(UNTESTABLE, "every difference is 0 (a degenerate quantity)")
    stuck = [r for r in rows if not r["can_reach_005"]]
    if stuck:
        worst = max(r["attainable_p"] for r in stuck)
        n = min(r["n_nonzero"] for r in stuck)
        return Verdict(UNTESTABLE, f"attainable Holm p {worst:.3f} >= 0.05 ({n} non-zero pairs)" + note)
    return Verdict(REPRODUCED, f"Holm p <= {max(r['p_holm'] for r in rows):.3f} for every pair" + note)


def significance_verdict(
    rows: list[dict], missing: list[str] = (), gated: dict[str, str] | None = None, notes: list[str] = ()
) -> Verdict:
    """ "Ours significantly better than each of ``rows``' methods" (one Holm family): :func:`pairs_verdict`."""
    return pairs_verdict(rows, missing, gated, notes)


def direction_verdict(row: dict | None, missing: list[str] = (), gated: str = "", notes: list[str] = ()) -> Verdict:
    """A claim of direction ("ours above theirs") judged on its Wilcoxon row's Holm-adjusted p: reproduced only
    when significant the stated way; a direction in the means alone is not evidence (not reproduced, with the
    means' direction and the p in the reason)."""
    if row is None:
        return pairs_verdict([], missing)
    v = pairs_verdict([row], missing, {_label(row): gated} if gated else None, notes)
    if v.verdict == NOT_REPRODUCED:
        side = "as stated" if row["mean_ours"] > row["mean_theirs"] else "the other way"
        v = Verdict(NOT_REPRODUCED, f"the means go {side}, not significantly (Holm p {row['p_holm']:.3f})")
    return v


def ranking_verdict(
    rows: list[dict], missing: list[str] = (), gated: dict[str, str] | None = None, notes: list[str] = ()
) -> Verdict:
    """ "The methods A, B rank above C, D": the pairs fixed before the data (each of A, B against each of C, D;
    one Holm family), each oriented "A minus C"; :func:`pairs_verdict`."""
    return pairs_verdict(rows, missing, gated, notes)


def skills_verdict(gime: dict[str, float], random: dict[str, float], rows: dict[str, dict]) -> Verdict:
    """ "GIME significantly better than random sampling on every skill": per skill, Holm over the skills.

    ``gime``/``random``: mean success per skill; ``rows``: per-skill Wilcoxon rows (GIME minus random, Holm
    over the skills).  A tie at the ceiling (both 1.00) is a tie, not a win: the claim is then not reproduced.
    """
    if not gime or not random:
        return Verdict(UNTESTABLE, "runs missing: a sampler has no runs")
    against = [s for s in gime if rows[s]["p_holm"] < ALPHA and rows[s]["hl"] < 0]
    if against:
        return Verdict(CONTRADICTED, f"random significantly better on {', '.join(against)}")
    ceiling = [s for s in gime if gime[s] >= 1.0 and random.get(s, np.nan) >= 1.0]
    weak = [
        s
        for s in gime
        if s not in ceiling and rows[s]["can_reach_005"] and not (rows[s]["p_holm"] < ALPHA and rows[s]["hl"] > 0)
    ]
    if ceiling or weak:
        parts = [f"tied at the ceiling on {', '.join(ceiling)}"] if ceiling else []
        parts += [f"not significantly better on {', '.join(weak)}"] if weak else []
        return Verdict(NOT_REPRODUCED, "; ".join(parts))
    stuck = [s for s in gime if not rows[s]["can_reach_005"]]
    if stuck:
        worst = max(rows[s]["attainable_p"] for s in stuck)
        return Verdict(UNTESTABLE, f"attainable Holm p {worst:.3f} >= 0.05 on {', '.join(stuck)}")
    return Verdict(REPRODUCED, f"Holm p <= {max(rows[s]['p_holm'] for s in gime):.3f} on all {len(gime)} skills")
