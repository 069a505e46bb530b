"""Statistics and verdicts on hand-made records: every verdict, the untestable cases included (no CLI)."""

import numpy as np
import pandas as pd
import pytest

from gim.evaluation.claims import learned_table, phase1_claims, phase2_claims, scenario_stats
from gim.evaluation.stats import comparison_table, hodges_lehmann, signed_rank_null_cdf, vargha_delaney_a12
from gim.evaluation.verdicts import (
    CONTRADICTED,
    NOT_REPRODUCED,
    REPRODUCED,
    UNTESTABLE,
    direction_verdict,
    learned,
    percentage,
    reward_range,
    scale_free,
    significance_verdict,
    skills_verdict,
)
from gim.skills.rewards import SKILL_NAMES

TEN = range(10)


def test_attainable_p_is_holm_adjusted_and_counts_only_non_zero_pairs():
    ours = {s: 10.0 + s for s in TEN}
    rows = comparison_table(ours, {"a": {s: float(s) for s in TEN}, "b": {s: float(s) for s in TEN}})
    # 10 non-zero pairs: 2 / 2**10 each; Holm over two doubles the smaller: 2 * 2 / 1024
    assert [r["attainable_p"] for r in rows] == pytest.approx([4 / 1024, 4 / 1024])
    assert all(r["can_reach_005"] for r in rows)
    zeros = {s: (10.0 + s if s < 5 else float(s)) for s in TEN}  # 5 ties: 5 non-zero pairs left
    rows = comparison_table(ours, {"a": zeros})
    assert rows[0]["n_nonzero"] == 5 and rows[0]["attainable_p"] == pytest.approx(0.0625)
    assert not rows[0]["can_reach_005"]


def test_hodges_lehmann_and_its_exact_interval_by_hand():
    d = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
    est, lo, hi = hodges_lehmann(d)
    # Walsh averages of 1..10 are symmetric about 5.5; P(T+ <= 8) = 0.0244 <= 0.025 < P(T+ <= 9): the 9th ones
    assert est == pytest.approx(5.5)
    walsh = np.sort([(d[i] + d[j]) / 2 for i in range(10) for j in range(i, 10)])
    assert (lo, hi) == (walsh[8], walsh[-9])
    assert signed_rank_null_cdf(10)[8] == pytest.approx(25 / 1024)
    assert np.isnan(hodges_lehmann(np.array([1.0, 2.0, 3.0]))[1])  # 3 pairs: no 95 % interval exists


def test_vargha_delaney_a12_by_hand():
    assert vargha_delaney_a12(np.array([3.0, 4.0]), np.array([1.0, 2.0])) == 1.0
    assert vargha_delaney_a12(np.array([1.0, 3.0]), np.array([2.0, 2.0])) == 0.5
    assert vargha_delaney_a12(np.array([2.0]), np.array([2.0])) == 0.5  # a tie counts half


def test_percentages_only_with_a_meaningful_denominator():
    assert percentage(0.6, 0.4, "hv") == (pytest.approx(50.0), "")
    assert np.isnan(percentage(0.6, 0.0, "hv")[0]) and "not positive" in percentage(0.6, 0.0, "hv")[1]
    # -558.7 % came from a negative mean: no percentage
    v, why = percentage(-300.0, -50.0, "reward", span=600.0)
    assert np.isnan(v) and "not positive" in why
    v, why = percentage(30.0, 5.0, "reward", span=100.0)  # 5 < 10 % of the range
    assert np.isnan(v) and "under 10 % of the range" in why
    assert percentage(30.0, 20.0, "reward", span=100.0)[0] == pytest.approx(50.0)
    assert reward_range({"gim_morl": -300.0, "ols": -800.0}, {"random_skills": -500.0, "random_actions": -850.0}) == 200
    assert scale_free(-300.0, -400.0, 200.0) == pytest.approx(0.5)
    assert np.isnan(reward_range({"gim_morl": -900.0}, {"random_actions": -850.0}))  # nothing above the floors


def _rows(ours, others):
    return comparison_table(ours, others)


def test_every_significance_verdict():
    ours = {s: 10.0 + s for s in TEN}
    better = _rows(ours, {"ols": {s: float(s) for s in TEN}, "tlo": {s: float(s) - 1 for s in TEN}})
    assert significance_verdict(better).verdict == REPRODUCED
    worse = _rows(ours, {"ols": {s: 20.0 + s for s in TEN}, "tlo": {s: float(s) for s in TEN}})
    assert significance_verdict(worse).verdict == CONTRADICTED
    noise = {s: 10.0 + s + (1.0 if s % 2 else -1.0) for s in TEN}
    v = significance_verdict(_rows(ours, {"ols": noise, "tlo": {s: float(s) for s in TEN}}))
    assert v.verdict == NOT_REPRODUCED and "ols" in v.reason
    six = {s: 10.0 + s for s in range(6)}
    v = significance_verdict(_rows(six, {"ols": {s: 0.0 for s in range(6)}, "tlo": {s: 0.0 for s in range(6)}}))
    assert v.verdict == UNTESTABLE and "attainable Holm p 0.062" in v.reason
    assert significance_verdict(better, missing=["tlo has no runs on TS (stationary)"]).verdict == UNTESTABLE
    v = significance_verdict(better, not_learned=["OLS"])
    assert v.verdict == UNTESTABLE and v.reason == "OLS did not beat the floors"
    same = _rows(ours, {"ols": dict(ours)})
    assert "degenerate" in significance_verdict(same).reason


def test_direction_claims_and_their_contradiction():
    ours = {s: 10.0 + s for s in TEN}
    row = _rows(ours, {"im_morl": {s: 20.0 + s for s in TEN}})[0]
    assert direction_verdict(True, row).verdict == REPRODUCED
    assert direction_verdict(False, row).verdict == CONTRADICTED
    weak = _rows(ours, {"im_morl": {s: 10.0 + s + (1.0 if s % 2 else -0.5) for s in TEN}})[0]
    assert direction_verdict(False, weak).verdict == NOT_REPRODUCED


def test_learned_needs_both_floors_and_falls_back_to_80_percent_of_seeds():
    ours = {s: 10.0 + s for s in TEN}
    floors = {"random_skills": {s: float(s) for s in TEN}, "random_actions": {s: float(s) - 5 for s in TEN}}
    assert learned(ours, floors)[0] is True
    floors["random_skills"] = {s: 10.0 + s + (1.0 if s % 2 else -1.0) for s in TEN}
    assert learned(ours, floors)[0] is False
    five = {s: 10.0 + s for s in range(5)}  # 5 pairs: the floor test is untestable, 80 % of seeds decides
    ok, why = learned(five, {"random_actions": {0: 11.0, 1: 0.0, 2: 0.0, 3: 0.0, 4: 0.0}})
    assert ok is True and "80 %" in why
    ok, _ = learned(five, {"random_actions": {0: 11.0, 1: 12.0, 2: 0.0, 3: 0.0, 4: 0.0}})
    assert ok is False
    assert learned(ours, {})[0] is None


def test_phase_1_ties_at_the_ceiling_are_ties_not_failures():
    gime = {s: 1.0 for s in SKILL_NAMES}
    rnd = {s: 1.0 for s in SKILL_NAMES}
    gime["bounce_back"], rnd["bounce_back"] = 0.6, 0.4
    rows = {s: {"p_holm": 1.0, "hl": 0.0} for s in SKILL_NAMES}
    v = skills_verdict(gime, rnd, rows)
    assert v.verdict == REPRODUCED and "9 tied at the ceiling" in v.reason
    assert skills_verdict(rnd | {"bounce_back": 1.0}, rnd | {"bounce_back": 1.0}, rows).verdict == UNTESTABLE
    gime["turn_around"], rnd["turn_around"] = 0.2, 0.9
    rows["turn_around"] = {"p_holm": 0.01, "hl": -0.7}
    assert skills_verdict(gime, rnd, rows).verdict == CONTRADICTED


def _runs(spec: dict[str, float], group="nonstationary", scen="ts", noise=0.5):
    rng = np.random.default_rng(0)
    rows = []
    for m, base in spec.items():
        for s in TEN:
            v = base + rng.normal(0, noise)
            rows.append({"method": m, "scenario": scen, "group": group, "seed": s, "sum_median": v, "hv": v / 100})
    return pd.DataFrame(rows)


def test_phase_2_claims_on_hand_made_records():
    paper = ["gim_morl", "im_morl", "ols", "tlo"]
    floors = ["random_skills", "random_actions"]
    labels = {m: m.upper() for m in paper + floors}
    df = _runs(
        {"gim_morl": 60.0, "im_morl": 40.0, "ols": 30.0, "tlo": 35.0, "random_skills": 10.0, "random_actions": 5.0}
    )
    stats = {("nonstationary", "ts"): scenario_stats(df, "nonstationary", "ts", paper, floors)}
    learnt = learned_table(df, paper, floors)
    assert learnt[("nonstationary", "ts", "ols")][0] is True
    claims = {c["claim"]: c for c in phase2_claims(df, stats, learnt, paper, labels)}
    ts = claims["non-stationary TS: GIM-MORL significantly best on median reward, by 30 % on average"]
    assert ts["verdict"] == REPRODUCED
    # the reward range runs from the best floor (10) to the best mean (60); GIM-MORL vs IM-MORL: +20 / 50
    im = next(r for r in ts["rows"] if r["method"] == "im_morl")
    assert im["scale_free"] == pytest.approx(0.4, abs=0.05) and im["pct"] == pytest.approx(50.0, abs=5)
    # SAR has no runs at all: untestable, runs missing
    sar = claims["non-stationary SAR: GIM-MORL significantly best on median reward, by 57 % on average"]
    assert sar["verdict"] == UNTESTABLE and sar["reason"].startswith("runs missing")
    # a comparator that learned nothing makes the claim untestable
    df2 = _runs(
        {"gim_morl": 60.0, "im_morl": 40.0, "ols": 10.0, "tlo": 35.0, "random_skills": 10.0, "random_actions": 5.0}
    )
    stats2 = {("nonstationary", "ts"): scenario_stats(df2, "nonstationary", "ts", paper, floors)}
    learnt2 = learned_table(df2, paper, floors)
    c = {c["claim"]: c for c in phase2_claims(df2, stats2, learnt2, paper, labels)}
    ts2 = c["non-stationary TS: GIM-MORL significantly best on median reward, by 30 % on average"]
    assert ts2["verdict"] == UNTESTABLE and ts2["reason"] == "OLS did not beat the floors"


def test_phase_1_claims_on_hand_made_records():
    rows = []
    for sampler, level in (("gime", 0.8), ("random", 0.5)):
        for s in TEN:
            for k, skill in enumerate(SKILL_NAMES):
                rows.append({"sampler": sampler, "seed": s, "skill": skill, "success": level + 0.01 * k})
    claims = phase1_claims(pd.DataFrame(rows))
    assert claims[0]["verdict"] == REPRODUCED
    assert claims[1]["verdict"] == NOT_REPRODUCED  # every margin is 0.3: the top two are not the paper's


def test_a_significant_opposite_contradicts_even_where_a_method_learned_nothing():
    ours = {s: 10.0 + s for s in TEN}
    worse = _rows(ours, {"ols": {s: 20.0 + s for s in TEN}, "tlo": {s: float(s) for s in TEN}})
    assert significance_verdict(worse, not_learned=["GIM-MORL"]).verdict == CONTRADICTED
    row = _rows(ours, {"im_morl": {s: 20.0 + s for s in TEN}})[0]
    assert direction_verdict(False, row, not_learned=["GIM-MORL"]).verdict == CONTRADICTED
    assert direction_verdict(True, row, not_learned=["GIM-MORL"]).verdict == UNTESTABLE


def test_a_missing_floor_makes_learned_unknown_not_a_family_of_one():
    ours = {s: 10.0 + s for s in TEN}
    ok, why = learned(ours, {"random_skills": {s: float(s) for s in TEN}, "random_actions": {}})
    assert ok is None and why == "floor runs missing: random_actions"
