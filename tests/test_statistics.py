"""Statistics and verdicts on hand-made records: every verdict, the untestable cases included (no CLI)."""

import numpy as np
import pandas as pd
import pytest

from gim.evaluation.claims import learned_table, phase1_claims, phase2_claims, scenario_stats
from gim.evaluation.verdicts import (
    CONTRADICTED,
    NOT_REPRODUCED,
    REPRODUCED,
    UNTESTABLE,
    direction_verdict,
    learned,
    pair_gate,
    percentage,
    reward_range,
    scale_free,
    significance_verdict,
    skills_verdict,
)
from gim.skills.rewards import SKILL_NAMES
from gim.stats import (
    comparison_table,
    exact_signed_rank_p,
    hodges_lehmann,
    min_wilcoxon_p,
    paired_wilcoxon,
    signed_rank_null_cdf,
    vargha_delaney_a12,
)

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
    # the learned gate is per comparison: a pair is untestable only when neither method beat the floors
    v = significance_verdict(better, gated={"ols": "neither GIM-MORL nor OLS beat the floors"})
    assert v.verdict == UNTESTABLE and v.reason == "neither GIM-MORL nor OLS beat the floors"
    v = significance_verdict(better, notes=["OLS did not beat the floors"])
    assert v.verdict == REPRODUCED and v.reason.endswith("; OLS did not beat the floors")
    # a testable pair that is not significant is evidence against the claim, whatever the gated pair says
    v = significance_verdict(
        _rows(ours, {"ols": noise, "tlo": {s: float(s) for s in TEN}}), gated={"tlo": "neither beat the floors"}
    )
    assert v.verdict == NOT_REPRODUCED and "ols" in v.reason
    same = _rows(ours, {"ols": dict(ours)})
    assert "degenerate" in significance_verdict(same).reason


def test_direction_claims_rest_on_the_holm_p_not_on_the_means():
    ours = {s: 10.0 + s for s in TEN}
    row = _rows(ours, {"im_morl": {s: 20.0 + s for s in TEN}})[0]
    assert direction_verdict(row).verdict == CONTRADICTED
    above = _rows(ours, {"im_morl": {s: float(s) for s in TEN}})[0]
    assert direction_verdict(above).verdict == REPRODUCED
    # ahead in the means, not significantly: a direction that could have come out by chance is not evidence
    weak = _rows(ours, {"im_morl": {s: 10.0 + s - (1.0 if s % 2 else -0.5) for s in TEN}})[0]
    assert weak["mean_ours"] > weak["mean_theirs"]
    v = direction_verdict(weak)
    assert v.verdict == NOT_REPRODUCED and v.reason.startswith("the means go as stated, not significantly")
    # the Holm p, not the raw p, decides a contradiction: one family of three, raw p 0.029, Holm p 0.088
    d = [-3.0, -2.5, -4.0, -1.0, -2.0, 2.1, -3.5, -1.5, 1.0, -2.2]
    rows = _rows(ours, {"im_morl": {s: ours[s] - d[s] for s in TEN}, "a": ours, "b": ours})
    r = rows[0]
    assert r["p"] < 0.05 <= r["p_holm"]
    assert direction_verdict(r).verdict == NOT_REPRODUCED


def test_learned_needs_both_floors_and_is_untestable_where_the_floor_test_cannot_reach_005():
    ours = {s: 10.0 + s for s in TEN}
    floors = {"random_skills": {s: float(s) for s in TEN}, "random_actions": {s: float(s) - 5 for s in TEN}}
    assert learned(ours, floors)[0] is True
    floors["random_skills"] = {s: 10.0 + s + (1.0 if s % 2 else -1.0) for s in TEN}
    assert learned(ours, floors)[0] is False
    five = {s: 10.0 + s for s in range(5)}  # 5 pairs: the floor test cannot reach 0.05, no fallback
    ok, why = learned(five, {"random_actions": {s: 0.0 for s in range(5)}})
    assert ok is None and why == "untestable (attainable p 0.062 against the floors)"
    assert learned(ours, {})[0] is None


def test_phase_1_needs_significance_per_skill_and_ties_at_the_ceiling_are_ties():
    better = {"p_holm": 0.01, "hl": 0.2, "can_reach_005": True, "attainable_p": 0.02}
    gime = {s: 0.9 for s in SKILL_NAMES}
    rnd = {s: 0.5 for s in SKILL_NAMES}
    rows = {s: dict(better) for s in SKILL_NAMES}
    assert skills_verdict(gime, rnd, rows).verdict == REPRODUCED
    # higher on every skill, but not significantly on one: not reproduced
    rows["bounce_back"] = {"p_holm": 0.2, "hl": 0.1, "can_reach_005": True, "attainable_p": 0.02}
    v = skills_verdict(gime, rnd, rows)
    assert v.verdict == NOT_REPRODUCED and v.reason == "not significantly better on bounce_back"
    # a tie at the ceiling is not a win
    rows["bounce_back"] = dict(better)
    gime["move_forward"] = rnd["move_forward"] = 1.0
    rows["move_forward"] = {"p_holm": 1.0, "hl": 0.0, "can_reach_005": False, "attainable_p": 1.0}
    v = skills_verdict(gime, rnd, rows)
    assert v.verdict == NOT_REPRODUCED and v.reason == "tied at the ceiling on move_forward"
    gime["turn_around"], rnd["turn_around"] = 0.2, 0.9
    rows["turn_around"] = {"p_holm": 0.01, "hl": -0.7, "can_reach_005": True, "attainable_p": 0.02}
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
    # a comparator that learned nothing no longer hides the evidence: GIM-MORL learned, so the pair is tested
    df2 = _runs(
        {"gim_morl": 60.0, "im_morl": 40.0, "ols": 10.0, "tlo": 35.0, "random_skills": 10.0, "random_actions": 5.0}
    )
    stats2 = {("nonstationary", "ts"): scenario_stats(df2, "nonstationary", "ts", paper, floors)}
    learnt2 = learned_table(df2, paper, floors)
    c = {c["claim"]: c for c in phase2_claims(df2, stats2, learnt2, paper, labels)}
    ts2 = c["non-stationary TS: GIM-MORL significantly best on median reward, by 30 % on average"]
    assert ts2["verdict"] == REPRODUCED and ts2["reason"].endswith("; OLS did not beat the floors")
    # GIM-MORL at the floors and OLS above them (TS non-stationary at the default budget, rules version 1): the
    # comparison with OLS is computed and says "not reproduced"; the pairs where neither learned are untestable
    df3 = _runs(
        {"gim_morl": 10.0, "im_morl": 10.0, "ols": 11.0, "tlo": 10.0, "random_skills": 10.0, "random_actions": 5.0},
        noise=2.0,
    )
    df3.loc[df3.method == "ols", "sum_median"] += 20.0
    stats3 = {("nonstationary", "ts"): scenario_stats(df3, "nonstationary", "ts", paper, floors)}
    learnt3 = learned_table(df3, paper, floors)
    assert learnt3[("nonstationary", "ts", "ols")][0] is True
    assert learnt3[("nonstationary", "ts", "gim_morl")][0] is False
    c3 = {c["claim"]: c for c in phase2_claims(df3, stats3, learnt3, paper, labels)}
    ts3 = c3["non-stationary TS: GIM-MORL significantly best on median reward, by 30 % on average"]
    assert ts3["verdict"] == CONTRADICTED and "GIM_MORL vs OLS significantly the other way" in ts3["reason"]


def test_phase_1_claims_on_hand_made_records():
    rows = []
    for sampler, level in (("gime", 0.8), ("random", 0.5)):
        for s in TEN:
            for k, skill in enumerate(SKILL_NAMES):
                rows.append({"sampler": sampler, "seed": s, "skill": skill, "success": level + 0.01 * k})
    claims = phase1_claims(pd.DataFrame(rows))
    assert claims[0]["verdict"] == REPRODUCED
    # every margin is 0.3: the top two are not the paper's, but an order of margins is not tested
    assert claims[1]["verdict"] == UNTESTABLE and claims[1]["reason"].startswith("no test of the margins' order")


def test_the_learned_gate_is_per_pair():
    status = {"GIM-MORL": False, "OLS": True, "TLO": None}
    assert pair_gate("GIM-MORL", "OLS", status) == (False, "GIM-MORL did not beat the floors")
    assert pair_gate("GIM-MORL", "TLO", status) == (True, "neither GIM-MORL nor TLO beat the floors")
    assert pair_gate("OLS", "OLS", status) == (False, "")
    ours = {s: 10.0 + s for s in TEN}
    worse = _rows(ours, {"ols": {s: 20.0 + s for s in TEN}, "tlo": {s: float(s) for s in TEN}})
    # a significant opposite in a pair where one method learned contradicts the claim
    v = significance_verdict(worse, notes=["GIM-MORL did not beat the floors"])
    assert v.verdict == CONTRADICTED and "ols significantly the other way" in v.reason
    # between two methods that both learned nothing it says nothing
    v = significance_verdict(worse, gated={"ols": "neither", "tlo": "neither"})
    assert v.verdict == UNTESTABLE
    row = _rows(ours, {"im_morl": {s: 20.0 + s for s in TEN}})[0]
    assert direction_verdict(row, gated="neither GIM-MORL nor IM-MORL beat the floors").verdict == UNTESTABLE


def test_the_ranking_claim_has_its_pairs_fixed_before_the_data_in_one_holm_family():
    paper = ["gim_morl", "im_morl", "ols", "tlo"]
    floors = ["random_skills", "random_actions"]
    labels = {m: m.upper() for m in paper + floors}
    spec = {"gim_morl": 40.0, "im_morl": 35.0, "ols": 60.0, "tlo": 55.0, "random_skills": 10.0, "random_actions": 5.0}
    df = _runs(spec, group="stationary")
    stats = {("stationary", "ts"): scenario_stats(df, "stationary", "ts", paper, floors)}
    claims = phase2_claims(df, stats, learned_table(df, paper, floors), paper, labels)
    rank = next(c for c in claims if c["claim"].startswith("stationary TS: OLS and TLO"))
    assert [r["label"] for r in rank["rows"]] == [
        "OLS vs GIM_MORL",
        "OLS vs IM_MORL",
        "TLO vs GIM_MORL",
        "TLO vs IM_MORL",
    ]
    assert rank["verdict"] == REPRODUCED
    # TLO level with GIM-MORL: the means may still put OLS and TLO on top, the family says not reproduced
    df2 = _runs(spec | {"tlo": 40.5}, group="stationary", noise=3.0)
    stats2 = {("stationary", "ts"): scenario_stats(df2, "stationary", "ts", paper, floors)}
    rank2 = next(
        c
        for c in phase2_claims(df2, stats2, learned_table(df2, paper, floors), paper, labels)
        if c["claim"].startswith("stationary TS: OLS and TLO")
    )
    assert rank2["verdict"] == NOT_REPRODUCED and "TLO vs GIM_MORL" in rank2["reason"]


def test_the_signed_rank_test_is_exact_with_ties_and_zeros():
    from scipy.stats import wilcoxon

    rng = np.random.default_rng(3)
    for n in (4, 7, 10, 13):
        d = rng.normal(size=n)
        assert exact_signed_rank_p(d)[1] == pytest.approx(wilcoxon(d, method="exact").pvalue)
    # 15 seeds, 5 non-zero differences all positive: SciPy's default gives 0.043, below what 5 pairs can reach
    ours = {s: float(s) + (1.0 + s if s < 5 else 0.0) for s in range(15)}
    theirs = {s: float(s) for s in range(15)}
    row = paired_wilcoxon(ours, theirs)
    assert row["n_nonzero"] == 5 and row["min_p"] == pytest.approx(0.0625)
    assert row["p"] >= row["min_p"] and row["p"] == pytest.approx(0.0625)
    # ties among the differences: every sign pattern over the mid-ranks, counted by hand (ranks 1.5, 1.5, 3)
    t, p = exact_signed_rank_p(np.array([1.0, -1.0, 2.0]))
    patterns = [a + b + c for a in (0, 1.5) for b in (0, 1.5) for c in (0, 3)]
    assert t == 4.5 and p == pytest.approx(
        min(1, 2 * min(np.mean([x <= 4.5 for x in patterns]), np.mean([x >= 4.5 for x in patterns])))
    )
    assert min_wilcoxon_p(5) == pytest.approx(0.0625)
    # a difference of rounding error is a tie for the test and for the counts beside it alike: 9 pairs, not 10
    row = paired_wilcoxon(
        {s: float(s) + (1e-12 if s == 0 else 1.0) for s in range(10)}, {s: float(s) for s in range(10)}
    )
    assert (row["wins"], row["ties"], row["n_nonzero"]) == (9, 1, 9)
    assert row["p"] == row["min_p"] == pytest.approx(2 / 2**9) and row["hl"] == 1.0


def test_hodges_lehmann_uses_the_tests_pairs_and_says_when_it_is_approximate():
    ours = {s: float(s) + (3.0 if s < 4 else 0.0) for s in range(10)}
    row = paired_wilcoxon(ours, {s: float(s) for s in range(10)})
    assert row["hl"] == 3.0  # the non-zero differences only; with the six zeros it would be 1.5
    assert row["hl_approximate"]  # the Walsh averages of four equal differences tie
    d = {s: float(s) + 0.1 * 2**s for s in range(10)}
    assert not paired_wilcoxon(d, {s: float(s) for s in range(10)})["hl_approximate"]


def test_a_missing_floor_makes_learned_unknown_not_a_family_of_one():
    ours = {s: 10.0 + s for s in TEN}
    ok, why = learned(ours, {"random_skills": {s: float(s) for s in TEN}, "random_actions": {}})
    assert ok is None and why == "floor runs missing: random_actions"
