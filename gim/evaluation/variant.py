"""A variant against the rules: one method's runs in two records folders, paired by seed (``gim compare``).

    gim compare BASE VARIANT --method gim_morl

BASE holds the runs under the rules (a one-commit run's records), VARIANT the same method's runs under a change
(an override, another commit), on the same seeds and so the same worlds and test preferences (refused otherwise).
The header names the rules on which the two sides' runs differ (:func:`gim.morl.rules.rule_differences`).  Per
scenario and group where both folders have the method's runs:
- on the seeds both have (the others are named): the two means, and the variant against the rules: wins,
  losses and ties, the exact signed-rank p, its Holm adjustment over the table's cells (one family: the
  variant's effect) and the attainable Holm p, Hodges-Lehmann with its 95 % interval, A12
  (:func:`gim.stats.paired_wilcoxon`);
- on each side's own seeds, as the report computes them: its floor check (Holm p over random actions and random
  skills, :func:`gim.evaluation.verdicts.learned`) and its normalised score against the oracle.  The floors and
  the oracle do not learn, so a side without runs of them takes the other folder's, when the two folders'
  budgets are the same and those runs test the same preferences (the table says so); otherwise it has none.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from gim.errors import UserError
from gim.evaluation.claims import GROUP_LABEL, GROUPS
from gim.evaluation.records import load_records, morl_frame, per_seed, report_scenarios, scenario_label
from gim.evaluation.verdicts import learned
from gim.metrics import normalised_score
from gim.morl.methods import label, method_key
from gim.morl.methods import methods as registered
from gim.morl.rules import rule_differences
from gim.stats import holm, paired_wilcoxon


@dataclass
class Side:
    """One records folder's runs, named for the table; ``lends``: whether the other side may take its floor and
    oracle runs (the same budgets)."""

    name: str
    df: pd.DataFrame
    lends: bool = True


def _cell(df: pd.DataFrame, scen: str, group: str, method: str | None = None) -> pd.DataFrame:
    part = df[(df.scenario == scen) & (df.group == group)]
    return part if method is None else part[part.method == method]


def _references(side: Side, other: Side, names: tuple[str, ...], scen: str, group: str, prefs: dict):
    """Per method of ``names`` (the floors or the oracle), its per-seed sums from ``side``'s folder, else from
    ``other``'s where ``other`` lends and its runs test the preferences ``prefs`` (seed -> array) does; and the
    methods taken from ``other``."""
    out, borrowed = {}, []
    for m in names:
        own = per_seed(side.df, m, scen, group, "sum_median")
        if not own and other.lends:
            runs = _cell(other.df, scen, group, m)
            same = all(
                s not in prefs or (p.shape == prefs[s].shape and np.allclose(p, prefs[s]))
                for s, p in zip(runs.seed, runs.preferences, strict=True)
            )
            own = per_seed(other.df, m, scen, group, "sum_median") if same else {}
            if own:
                borrowed.append(m)
        out[m] = own
    return out, borrowed


def _preferences(side: Side, method: str, scen: str, group: str) -> dict:
    """Seed -> the test preferences of ``side``'s run of ``method``."""
    runs = _cell(side.df, scen, group, method)
    return {int(s): p for s, p in zip(runs.seed, runs.preferences, strict=True)}


def _same_worlds(base: Side, variant: Side, method: str, scen: str, group: str, seeds: list[int]) -> None:
    """UserError (one line) when a paired seed's runs test different preferences: not the same protocol."""
    a, b = _preferences(base, method, scen, group), _preferences(variant, method, scen, group)
    for s in seeds:
        if a[s].shape != b[s].shape or not np.allclose(a[s], b[s]):
            raise UserError(
                f"{method} on {scenario_label(scen)} ({group}), seed {s}: {base.name} and {variant.name} test "
                "different preferences; a paired comparison needs the same seeds, worlds and test preferences"
            )


def side_cells(side: Side, other: Side, method: str, scen: str, group: str) -> dict:
    """One side's floor check and normalised score in one scenario and group, on all its runs of ``method``
    (the report's numbers), and the floor and oracle runs it took from ``other``."""
    values = per_seed(side.df, method, scen, group, "sum_median")
    prefs = _preferences(side, method, scen, group)
    floors, floors_borrowed = _references(side, other, registered("floor"), scen, group, prefs)
    oracle, oracle_borrowed = _references(side, other, registered("ceiling"), scen, group, prefs)
    ok, why = learned(values, floors) if floors else (None, "no floors registered")
    means = [float(np.mean(list(v.values()))) for v in floors.values() if v]
    ceiling = [float(np.mean(list(v.values()))) for v in oracle.values() if v]
    mean = float(np.mean(list(values.values())))
    score = normalised_score(mean, max(means), ceiling[0]) if means and ceiling else float("nan")
    return {
        "seeds": len(values),
        "learned": ok,
        "learned_why": why,
        "normalised": score,
        "borrowed": [*floors_borrowed, *oracle_borrowed],
    }


def variant_rows(base: Side, variant: Side, method: str) -> list[dict]:
    """One row per scenario and group where both sides have ``method``'s runs, paired on the seeds both have;
    Holm over the rows' p (``p_holm``) and over their attainable p (``attainable_p``)."""
    rows = []
    for group in GROUPS:
        for scen in report_scenarios(pd.concat([base.df, variant.df])):
            a = per_seed(base.df, method, scen, group, "sum_median")
            b = per_seed(variant.df, method, scen, group, "sum_median")
            seeds = sorted(set(a) & set(b))
            if not seeds:
                continue
            _same_worlds(base, variant, method, scen, group, seeds)
            r = paired_wilcoxon(b, a)
            rows.append(
                {
                    "scenario": scen,
                    "group": group,
                    "seeds": seeds,
                    "dropped": r["dropped_seeds"],
                    "base_mean": r["mean_theirs"],
                    "variant_mean": r["mean_ours"],
                    **{k: r[k] for k in ("wins", "losses", "ties", "p", "min_p", "hl", "hl_low", "hl_high", "a12")},
                    "base": side_cells(base, variant, method, scen, group),
                    "variant": side_cells(variant, base, method, scen, group),
                }
            )
    for key, source in (("p_holm", "p"), ("attainable_p", "min_p")):
        for row, adj in zip(rows, holm([r[source] for r in rows]), strict=True):
            row[key] = adj
    return rows


def _fmt(x: float, digits: int = 2) -> str:
    """A number for the table; ``n/a`` for nan (no interval with so few pairs, no oracle)."""
    return f"{x:.{digits}f}" if np.isfinite(x) else "n/a"


def _check(cells: dict) -> str:
    """A side's floor check in words: yes or no with its Holm p, or untestable with the reason."""
    ok, why = cells["learned"], cells["learned_why"]
    if ok is None:
        return why if why.startswith("untestable") else f"untestable ({why})"
    return f"{'yes' if ok else 'no'} ({why})"


def variant_table(rows: list[dict], base: str, variant: str) -> list[str]:
    """The rows as a Markdown table, then the lines that name the seeds left unpaired and the floor and oracle
    runs a side took from the other folder."""
    md = [
        f"| scenario, group | paired seeds | {base} | {variant} | {variant} - {base}: wins-losses, p (Holm p; "
        f"attainable), HL [95 % CI], A12 | floor check, {base} | floor check, {variant} | normalised, {base} / "
        f"{variant} |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    notes = []
    for r in rows:
        cell = f"{scenario_label(r['scenario'])} {GROUP_LABEL[r['group']]}"
        tied = f" ({r['ties']} tied)" if r["ties"] else ""
        md.append(
            f"| {cell} | {len(r['seeds'])} | {_fmt(r['base_mean'])} | {_fmt(r['variant_mean'])} | "
            f"{r['wins']}-{r['losses']}{tied}, {_fmt(r['p'], 3)} ({_fmt(r['p_holm'], 3)}; "
            f"{_fmt(r['attainable_p'], 3)}), {_fmt(r['hl'])} [{_fmt(r['hl_low'])}, {_fmt(r['hl_high'])}], "
            f"{_fmt(r['a12'])} | {_check(r['base'])} | {_check(r['variant'])} | {_fmt(r['base']['normalised'])} / "
            f"{_fmt(r['variant']['normalised'])} |"
        )
        if r["dropped"]:
            notes.append(f"- {cell}: seeds {r['dropped']} have a run on one side only: not paired")
        for name, other, side in ((base, variant, r["base"]), (variant, base, r["variant"])):
            if side["borrowed"]:
                runs = " and ".join(label(m) for m in side["borrowed"])
                notes.append(f"- {cell}: {name} takes the runs of {runs} from {other}")
    return [*md, "", *notes]


def compare_folders(base: Path, variant: Path, method: str) -> list[str]:
    """``gim compare``'s text: the records each folder refused, the two sides' budgets and the rules on which
    their runs of ``method`` differ, then the table (UserError, one line, for bad input)."""
    method = method_key(method, "--method")
    names = (base.name, variant.name) if base.name != variant.name else (str(base), str(variant))
    sides, refused = [], []
    for name, folder in zip(names, (base, variant), strict=True):
        records = load_records(folder)
        refused += [f"refused: {path}: {why}" for path, why in records.refused]
        df = morl_frame(records)
        if len(set(df.budget)) > 1:
            raise UserError(f"{folder}'s records mix budgets ({', '.join(sorted(set(df.budget)))}); one per folder")
        if method not in set(df.method):
            have = ", ".join(sorted(set(df.method))) or "none"
            raise UserError(f"{name} has no runs of {method} (its methods: {have})")
        sides.append(Side(name, df))
    same_budget = set(sides[0].df.budget) == set(sides[1].df.budget)
    sides = [Side(s.name, s.df, lends=same_budget) for s in sides]
    rows = variant_rows(*sides, method)
    if not rows:
        raise UserError(f"{names[0]} and {names[1]} share no seed of {method} in any scenario and group")
    rules = [rule_differences(list(s.df[s.df.method == method].rules)) for s in sides]
    head = [
        *refused,
        f"{method}: {names[1]} against {names[0]}, sum of median rewards; the means and the test over the seeds "
        "both have, Holm over the table's cells; each side's floor check and normalised score over its own runs.",
        *(f"- {s.name}: budget {', '.join(sorted(set(s.df.budget)))}" for s in sides),
        *(f"- only {s.name}'s runs of {method}: {line}" for s, own, theirs in
          ((sides[0], rules[0], rules[1]), (sides[1], rules[1], rules[0])) for line in own if line not in theirs),
    ]  # fmt: skip
    if not same_budget:
        head.append("- the budgets differ: neither side takes the other's floor or oracle runs")
    return [*head, "", *variant_table(rows, *names)]
