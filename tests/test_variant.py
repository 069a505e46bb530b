"""``gim compare``: a variant's runs against the rules' runs of one method, paired by seed, by hand."""

import json

import numpy as np
import pytest

from gim.errors import UserError
from gim.evaluation.variant import compare_folders

from conftest import gim_in_process

PREFS = [[0.5, 0.5]] * 10


def _run(root, method, seed, total, scenario="ts", group="stationary", prefs=PREFS, budget="default"):
    """One finished run whose sum of median rewards is ``total`` (ten equal medians)."""
    d = root / "morl" / scenario / group / method / f"seed{seed}"
    d.mkdir(parents=True)
    summary = {
        "method": method,
        "scenario": scenario,
        "group": group,
        "seed": seed,
        "budget": budget,
        "test_preferences": prefs,
        "median_scalarised": [total / 10] * 10,
        "mean_vector_returns": [[total / 10, 0.0]] * 10,
        "sum_of_median_rewards": total,
    }
    (d / "summary.json").write_text(json.dumps(summary))


def _folders(tmp_path):
    """The rules' folder: GIM-MORL 10 + s on seed s, both floors (0 and -1), the oracle (50); the variant's:
    GIM-MORL alone, 30 + 2 s."""
    base, variant = tmp_path / "rules", tmp_path / "variant"
    for s in range(10):
        _run(base, "gim_morl", s, 10.0 + s)
        _run(base, "random_actions", s, 0.0)
        _run(base, "random_skills", s, -1.0)
        _run(base, "oracle", s, 50.0)
        _run(variant, "gim_morl", s, 30.0 + 2 * s)
    return base, variant


def test_a_variant_is_compared_with_the_rules_seed_by_seed(tmp_path):
    base, variant = _folders(tmp_path)
    lines = compare_folders(base, variant, "gim_morl")
    row = next(line for line in lines if line.startswith("| TS stationary |"))
    # differences 20 + s, all positive: exact p 2 / 2**10 = 0.002 (one cell: Holm leaves it); HL, the median of
    # the Walsh averages of 20..29, is 24.5; its 95 % interval runs from the 9th smallest of the 55 averages to the
    # 9th largest (P(T+ <= 8) = 0.024 for 10 pairs): 20 + (i + j) / 2 with i + j = 4 (the 7th-9th), 22, and 27;
    # A12 1 (every variant run above every rules run)
    cells = row.split(" | ")
    assert cells[1:4] == ["10", "14.50", "39.00"]
    assert cells[4] == "10-0, 0.002 (0.002; 0.002), 24.50 [22.00, 27.00], 1.00"
    # both beat both floors on every seed: Holm p 2 x 0.002 = 0.004; normalised (mean - 0) / (50 - 0)
    assert cells[5] == "yes (Holm p 0.004 against the floors)" and cells[6] == cells[5]
    assert cells[7] == "0.29 / 0.78 |"
    assert "- TS stationary: variant takes the runs of random actions and random skills and oracle from rules" in lines
    assert lines[0].startswith("gim_morl: variant against rules, sum of median rewards; the means and the test over")
    assert "- rules: budget default" in lines and "- variant: budget default" in lines


def test_only_the_seeds_both_folders_have_are_paired_and_ties_are_counted(tmp_path):
    base, variant = _folders(tmp_path)
    for s in (8, 9):  # the variant lacks two seeds
        for f in (variant / "morl/ts/stationary/gim_morl" / f"seed{s}").iterdir():
            f.unlink()
        (variant / "morl/ts/stationary/gim_morl" / f"seed{s}").rmdir()
    (variant / "morl/ts/stationary/gim_morl/seed0/summary.json").unlink()
    (variant / "morl/ts/stationary/gim_morl/seed0").rmdir()
    _run(variant, "gim_morl", 0, 10.0)  # seed 0 the same as the rules': a tie
    lines = compare_folders(base, variant, "gim_morl")
    cells = next(line for line in lines if line.startswith("| TS stationary |")).split(" | ")
    assert cells[1] == "8"  # seeds 0-7
    # the means over the paired seeds: the rules' 10..17, the variant's 10 (seed 0) and 32..44
    assert cells[2:4] == [f"{np.mean([10.0 + s for s in range(8)]):.2f}", "34.50"]
    assert cells[4].startswith("7-0 (1 tied), 0.016 (0.016; 0.016)")  # 7 non-zero differences: 2 / 2**7
    # each side's floor check over its own runs: the variant's 8, ahead on each: 2 x 2 / 2**8 = 0.016
    assert cells[5] == "yes (Holm p 0.004 against the floors)" and cells[6] == "yes (Holm p 0.016 against the floors)"
    assert "- TS stationary: seeds [8, 9] have a run on one side only: not paired" in lines


def test_a_comparison_needs_the_same_test_preferences_and_runs_of_the_method(tmp_path):
    base, variant = _folders(tmp_path)
    other = tmp_path / "other"
    _run(other, "gim_morl", 3, 1.0, prefs=[[0.9, 0.1]] * 10)
    with pytest.raises(UserError, match=r"gim_morl on TS \(stationary\), seed 3: rules and other test different"):
        compare_folders(base, other, "gim_morl")
    _run(base, "ols", 0, 5.0)  # the rules ran OLS, the variant did not
    with pytest.raises(UserError, match=r"^variant has no runs of ols \(its methods: gim_morl\)$"):
        compare_folders(base, variant, "ols")
    _run(tmp_path / "far", "gim_morl", 0, 1.0, scenario="sar")
    with pytest.raises(UserError, match="share no seed of gim_morl"):
        compare_folders(base, tmp_path / "far", "gim_morl")


def test_a_variant_at_another_budget_takes_no_floor_runs_from_the_rules(tmp_path):
    base, _ = _folders(tmp_path)
    longer = tmp_path / "long"
    for s in range(10):
        _run(longer, "gim_morl", s, 30.0 + 2 * s, budget="long")
    lines = compare_folders(base, longer, "GIM-MORL")  # the method's name as the report prints it
    cells = next(line for line in lines if line.startswith("| TS stationary |")).split(" | ")
    assert cells[4].startswith("10-0, 0.002 (0.002; 0.002)")  # the paired test still runs: the same seeds
    assert cells[6] == "untestable (floor runs missing: random_actions, random_skills)" and cells[7] == "0.29 / n/a |"
    assert "- the budgets differ: neither side takes the other's floor or oracle runs" in lines
    assert not any("takes the runs of" in line for line in lines)
    valid = "gim-morl, im-morl, ols, tlo, gim-morl-drift, "  # every registered method, the paper's first
    with pytest.raises(UserError, match=rf"^unknown method 'nsga' in --method; valid: {valid}"):
        compare_folders(base, longer, "nsga")


def test_gim_compare_prints_the_table_and_refuses_bad_input_in_one_line(tmp_path):
    base, variant = _folders(tmp_path)
    out = gim_in_process("compare", str(base), str(variant), "--method", "gim-morl")
    assert out.returncode == 0, out.stderr
    assert "| TS stationary | 10 | 14.50 | 39.00 | 10-0, 0.002 (0.002; 0.002)" in out.stdout
    bad = gim_in_process("compare", str(base), str(tmp_path / "nowhere"))
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.strip().splitlines() == [f"gim: error: no records at {tmp_path / 'nowhere'}: not a folder; "
                                               "run 'gim skills train' / 'gim morl run' first"]  # fmt: skip
