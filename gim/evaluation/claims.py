"""The paper's claims and the project's floor checks, as pure functions over the per-seed tables.

Input tables: phase 1, one row per (sampler, seed, skill) with ``success``;
phase 2, one row per run with ``method, scenario, group, seed, sum_median, hv``.
Every comparison is paired by seed (seeds missing for one side are dropped and
named).  The Holm family of a paper claim holds the paper's methods only; the
floor checks have a family of their own per method.  Output: dicts with
``claim``, ``measured``, ``verdict``, ``reason`` and the statistics behind them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gim.evaluation.records import per_seed
from gim.evaluation.verdicts import (
    FLOOR_MISSING,
    UNTESTABLE,
    Verdict,
    direction_verdict,
    learned,
    pair_gate,
    percentage,
    ranking_verdict,
    reward_range,
    scale_free,
    significance_verdict,
    skills_verdict,
)
from gim.skills.rewards import SKILL_NAMES
from gim.stats import comparison_table, holm, paired_wilcoxon

OURS = "gim_morl"
PAPER_SCENARIOS = ("sar", "ts", "rg")  # the scenarios the paper's claims are about
GROUPS = ("stationary", "nonstationary")
GROUP_LABEL = {"stationary": "stationary", "nonstationary": "non-stationary"}  # the paper's spelling
PAPER_NONSTATIONARY_GAIN = {"sar": 57.0, "ts": 30.0, "rg": 65.0}
PAPER_HV_GAIN = 50.0


def _claim(claim: str, measured: str, v: Verdict, **stats) -> dict:
    return {"claim": claim, "measured": measured, "verdict": v.verdict, "reason": v.reason, **stats}


# -- phase 1 -------------------------------------------------------------------------
def skill_table(sk: pd.DataFrame) -> dict[str, dict]:
    """Per skill: GIME's and random's mean success and the paired test (one Holm family over the skills)."""
    g = {s: dict(zip(p.seed, p.success, strict=True)) for s, p in sk[sk.sampler == "gime"].groupby("skill")}
    r = {s: dict(zip(p.seed, p.success, strict=True)) for s, p in sk[sk.sampler == "random"].groupby("skill")}
    skills = [s for s in SKILL_NAMES if s in g and s in r]
    out = {}
    if not skills:
        return out
    rows = [{"method": s, **paired_wilcoxon(g[s], r[s])} for s in skills]
    for row, adj, att in zip(rows, holm([x["p"] for x in rows]), holm([x["min_p"] for x in rows]), strict=True):
        row.update(p_holm=adj, attainable_p=att, can_reach_005=att < 0.05)
        out[row["method"]] = row
    return out


def phase1_claims(sk: pd.DataFrame) -> list[dict]:
    table = skill_table(sk)
    if not table:
        v = Verdict(UNTESTABLE, "runs missing: a sampler has no runs")
        return [
            _claim("GIME outperforms random sampling on every skill", "n/a", v),
            _claim("the margin is largest on bounce back and turn around", "n/a", v),
        ]
    gime = {s: r["mean_ours"] for s, r in table.items()}
    rnd = {s: r["mean_theirs"] for s, r in table.items()}
    v = skills_verdict(gime, rnd, table)
    ahead = sum(gime[s] > rnd[s] for s in table)
    ceiling = sum(gime[s] >= 1 and rnd[s] >= 1 for s in table)
    out = [
        _claim(
            "GIME outperforms random sampling on every skill",
            f"GIME higher on {ahead} of {len(table)} skills ({ceiling} tied at 1.00)",
            v,
        )
    ]
    margins = {s: gime[s] - rnd[s] for s in table}
    top2 = sorted(margins, key=margins.get, reverse=True)[:2]
    below = [s for s in table if not (gime[s] >= 1 and rnd[s] >= 1)]
    holds = set(top2) == {"bounce_back", "turn_around"}
    if len(below) < 2:
        v2 = Verdict(UNTESTABLE, "fewer than two skills below the ceiling")
    else:
        # a ranking of margins has no test here: what the means show is reported, and is not evidence
        v2 = Verdict(
            UNTESTABLE,
            f"no test of the margins' order (the paper's two are {'' if holds else 'not '}the largest in the means)",
        )
    out.append(_claim("the margin is largest on bounce back and turn around", f"largest: {', '.join(top2)}", v2))
    return out


# -- phase 2 -------------------------------------------------------------------------
def learned_table(df: pd.DataFrame, methods: list[str], floors: list[str]) -> dict[tuple, tuple[bool | None, str]]:
    """(group, scenario, method) -> (did it beat every floor?, why)."""
    out = {}
    for group in GROUPS:
        for scen in PAPER_SCENARIOS:
            fl = {f: per_seed(df, f, scen, group, "sum_median") for f in floors}
            for m in methods:
                ours = per_seed(df, m, scen, group, "sum_median")
                if ours:
                    out[(group, scen, m)] = learned(ours, fl)
    return out


def scenario_stats(df: pd.DataFrame, group: str, scen: str, paper: list[str], floors: list[str]) -> dict:
    """GIM-MORL against the paper's other methods (one Holm family) on both metrics, with percentages."""
    means = {m: float(np.mean(list(v.values()))) for m in paper if (v := per_seed(df, m, scen, group, "sum_median"))}
    fmeans = {f: float(np.mean(list(v.values()))) for f in floors if (v := per_seed(df, f, scen, group, "sum_median"))}
    span = reward_range(means, fmeans)
    ours = {c: per_seed(df, OURS, scen, group, c) for c in ("sum_median", "hv")}
    others = [m for m in paper if m != OURS and per_seed(df, m, scen, group, "sum_median")]
    out = {"range": span, "means": means, "floor_means": fmeans}
    for col, kind in (("sum_median", "reward"), ("hv", "hv")):
        rows = comparison_table(ours[col], {m: per_seed(df, m, scen, group, col) for m in others}) if ours[col] else []
        for r in rows:
            r["pct"], r["pct_why"] = percentage(r["mean_ours"], r["mean_theirs"], kind, span)
            r["scale_free"] = scale_free(r["mean_ours"], r["mean_theirs"], span) if kind == "reward" else float("nan")
        out[col] = {r["method"]: r for r in rows}
    return out


def _missing(df, methods, scen, group) -> list[str]:
    return [f"{m} has no runs on {scen.upper()} ({group})" for m in methods if not per_seed(df, m, scen, group, "hv")]


def _no_floor(learnt: dict, methods, scen, group) -> list[str]:
    """Methods whose floor runs are missing (the claim is then untestable: runs missing)."""
    return [m for m in methods if (group, scen, m) in learnt and learnt[(group, scen, m)][1].startswith(FLOOR_MISSING)]


def _status(learnt: dict, methods, scen, group, labels) -> dict[str, bool | None]:
    """Label -> did it beat the floors (True / False / None: untestable or unknown)."""
    return {labels[m]: learnt.get((group, scen, m), (None, ""))[0] for m in methods}


def _gates(rows: list[dict], status: dict, labels) -> tuple[dict[str, str], list[str]]:
    """Per row (its ``label``): the learned gate of its pair (:func:`pair_gate`), and the notes of the rest."""
    gated, notes = {}, []
    for r in rows:
        shut, why = pair_gate(labels[r["a"]], labels[r["b"]], status)
        if shut:
            gated[r["label"]] = why
        elif why:
            notes.append(why)
    return gated, notes


def _pair_rows(df, pairs: list[tuple[str, str]], scen, group, col, labels) -> list[dict]:
    """One Holm family of paired tests, each row "a minus b", labelled "A vs B"."""
    rows = []
    for a, b in pairs:
        r = paired_wilcoxon(per_seed(df, a, scen, group, col), per_seed(df, b, scen, group, col))
        rows.append({"method": b, "a": a, "b": b, "label": f"{labels[a]} vs {labels[b]}", **r})
    for r, adj, att in zip(rows, holm([r["p"] for r in rows]), holm([r["min_p"] for r in rows]), strict=True):
        r.update(p_holm=adj, attainable_p=att, can_reach_005=att < 0.05)
    return rows


def _fmt(x: float, digits: int = 2) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _row_text(r: dict, labels) -> str:
    approx = " (approximate: tied Walsh averages)" if r.get("hl_approximate") else ""
    return (
        f"{r['label']}: Holm p {_fmt(r['p_holm'], 3)} (attainable {_fmt(r['attainable_p'], 3)}), "
        f"HL {_fmt(r['hl'])} [{_fmt(r['hl_low'])}, {_fmt(r['hl_high'])}]{approx}, A12 {_fmt(r['a12'])}"
    )


def phase2_claims(df: pd.DataFrame, stats: dict, learnt: dict, paper: list[str], labels: dict) -> list[dict]:
    """The paper's phase-2 claims, one per scenario (the paper states them per scenario)."""
    claims = []
    for scen in PAPER_SCENARIOS:
        group = "stationary"
        status = _status(learnt, paper, scen, group, labels)
        missing = _missing(df, paper, scen, group)
        if _no_floor(learnt, paper, scen, group):
            missing = missing + [FLOOR_MISSING]
        # the pairs fixed before the data: each of OLS, TLO against each of GIM-MORL, IM-MORL (one Holm family)
        rank_pairs = [(a, b) for a in ("ols", "tlo") for b in (OURS, "im_morl") if a in paper and b in paper]
        rows = [] if missing else _pair_rows(df, rank_pairs, scen, group, "sum_median", labels)
        gated, notes = _gates(rows, status, labels)
        v = ranking_verdict(rows, missing, gated, notes)
        st = stats.get((group, scen))
        means = st["means"] if st else {}
        top = sorted(means, key=lambda m: -means[m])[:2]
        measured = f"highest means: {', '.join(labels[m] for m in top) or 'n/a'}"
        if rows:
            measured += "; " + "; ".join(_row_text(r, labels) for r in rows)
        claims.append(
            _claim(
                f"stationary {scen.upper()}: OLS and TLO achieve the highest sum of median rewards",
                measured,
                v,
                rows=rows,
            )
        )
        mo = [OURS, "im_morl"]
        row = st["sum_median"].get("im_morl") if st else None
        miss = _missing(df, mo, scen, group)
        if _no_floor(learnt, mo, scen, group):
            miss.append(FLOOR_MISSING)
        shut, why = pair_gate(labels[OURS], labels["im_morl"], status)
        if row is not None:
            row = {**row, "label": f"{labels[OURS]} vs {labels['im_morl']}"}
        v = direction_verdict(row, miss, why if shut else "", [] if shut else [why])
        measured = f"{_fmt(row['mean_ours'])} vs {_fmt(row['mean_theirs'])}; {_row_text(row, labels)}" if row else "n/a"
        claims.append(_claim(f"stationary {scen.upper()}: GIM-MORL above IM-MORL", measured, v))
    hv_pcts = []
    for scen in PAPER_SCENARIOS:
        group = "nonstationary"
        st = stats.get((group, scen))
        status = _status(learnt, paper, scen, group, labels)
        missing = _missing(df, paper, scen, group)
        if _no_floor(learnt, paper, scen, group):
            missing = missing + [FLOOR_MISSING]
        for col, paper_gain in (("sum_median", PAPER_NONSTATIONARY_GAIN[scen]), ("hv", None)):
            rows = [
                {**r, "a": OURS, "b": r["method"], "label": f"{labels[OURS]} vs {labels[r['method']]}"}
                for r in (st[col].values() if st else [])
            ]
            gated, notes = _gates(rows, status, labels)
            v = significance_verdict(rows, missing, gated, notes)
            pcts = [r["pct"] for r in rows if np.isfinite(r["pct"])]
            why = sorted({r["pct_why"] for r in rows if not np.isfinite(r["pct"])}) or ["runs missing"]
            gain = float(np.mean(pcts)) if pcts and len(pcts) == len(rows) else float("nan")
            if col == "hv":
                hv_pcts.append(gain)
            parts = [_row_text(r, labels) for r in rows]
            magnitude = f"mean gain {_fmt(gain, 1)} %" if np.isfinite(gain) else f"mean gain n/a ({'; '.join(why)})"
            if col == "sum_median":
                sf = [r["scale_free"] for r in rows if np.isfinite(r["scale_free"])]
                magnitude += f"; scale-free {_fmt(float(np.mean(sf)), 3)} of the range" if sf else ""
                claim = (
                    f"non-stationary {scen.upper()}: GIM-MORL significantly best on median reward, "
                    f"by {paper_gain:.0f} % on average"
                )
            else:
                claim = f"non-stationary {scen.upper()}: GIM-MORL significantly best on hypervolume"
            claims.append(_claim(claim, magnitude + "; " + "; ".join(parts) if parts else magnitude, v, rows=rows))
    defined = [g for g in hv_pcts if np.isfinite(g)]
    hv_rows = [c for c in claims if "hypervolume" in c["claim"]]
    verdicts = [c["verdict"] for c in hv_rows]
    if all(x == "reproduced" for x in verdicts) and verdicts:
        v = Verdict("reproduced", "significant in every scenario")
    elif "contradicted" in verdicts:
        v = Verdict("contradicted", "significantly worse in a scenario")
    elif "not reproduced" in verdicts:
        v = Verdict("not reproduced", "not significant in every scenario")
    else:
        where = [
            c["claim"].split(":")[0].removeprefix("non-stationary ") for c in hv_rows if c["verdict"] == UNTESTABLE
        ]
        v = Verdict(UNTESTABLE, "untestable in " + ", ".join(where))
    claims.append(
        _claim(
            f"non-stationary: GIM-MORL best on hypervolume, by {PAPER_HV_GAIN:.0f} % on average over the scenarios",
            f"{_fmt(float(np.mean(defined)), 1) if defined else 'n/a'} % over {len(defined)} of {len(hv_pcts)} "
            "scenarios with a defined percentage",
            v,
        )
    )
    return claims


def floor_checks(learnt: dict, labels: dict) -> list[dict]:
    """The project's check, not the paper's: did GIM-MORL learn (beat both floors) in each scenario and group?"""
    out = []
    for group in GROUPS:
        for scen in PAPER_SCENARIOS:
            if (group, scen, OURS) not in learnt:
                continue
            ok, why = learnt[(group, scen, OURS)]
            v = Verdict(UNTESTABLE, why) if ok is None else Verdict("reproduced" if ok else "not reproduced", why)
            out.append(
                _claim(
                    f"(project check, not the paper's) {GROUP_LABEL[group]} {scen.upper()}: GIM-MORL beats both floors",
                    "learned" if ok else ("n/a" if ok is None else "did not beat the floors"),
                    v,
                )
            )
    return out
