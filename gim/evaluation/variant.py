"""A variant against the rules: one method's runs in two records folders, paired by seed (``gim compare``).

    gim compare BASE VARIANT --method gim_morl

BASE holds the runs under the rules (a one-commit run's records), VARIANT the same method's runs under a change
(an override, another commit), on the same seeds and so the same worlds and test preferences (refused otherwise).
Per scenario and group where both folders have the method's runs, on the seeds both have:
- the two means, and the variant against the rules: wins and losses, the exact signed-rank p, its Holm
  adjustment over the table's cells (one family: the variant's effect), Hodges-Lehmann with its 95 % interval,
  A12 (:func:`gim.stats.paired_wilcoxon`);
- each side's floor check (the report's: Holm p over random actions and random skills,
  :func:`gim.evaluation.verdicts.learned`) and normalised score against the oracle.  The floors and the oracle
  do not learn, so each side takes its own folder's runs of them, or the other folder's where its own has none
  (the row says so).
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
from gim.morl.methods import label
from gim.stats import holm, paired_wilcoxon


@dataclass
class Side:
    """One records folder's runs, named for the table."""

    name: str
    df: pd.DataFrame


def _references(side: Side, other: Side, names: tuple[str, ...], scen: str, group: str):
    """Per method of ``names`` (the floors or the oracle), its per-seed sums from ``side``'s folder, else from
    ``other``'s; and the methods that came from ``other``."""
    out, borrowed = {}, []
    for m in names:
        own = per_seed(side.df, m, scen, group, "sum_median")
        if not own:
            own = per_seed(other.df, m, scen, group, "sum_median")
            borrowed += [m] if own else []
        out[m] = own
    return out, borrowed


def _same_worlds(base: Side, variant: Side, method: str, scen: str, group: str, seeds: list[int]) -> None:
    """UserError (one line) when a paired seed's runs test different preferences: not the same protocol."""
    for s in seeds:
        a, b = (
            side.df[
                (side.df.method == method) & (side.df.scenario == scen) & (side.df.group == group) & (side.df.seed == s)
            ].preferences.iloc[0]
            for side in (base, variant)
        )
        if a.shape != b.shape or not np.allclose(a, b):
            raise UserError(
                f"{method} on {scenario_label(scen)} ({group}), seed {s}: {base.name} and {variant.name} test "
                "different preferences; a paired comparison needs the same seeds, worlds and test preferences"
            )


def _side_cells(side: Side, other: Side, values: dict[int, float], scen: str, group: str) -> dict:
    from gim.morl.methods import methods as registered

    floors, floors_borrowed = _references(side, other, tuple(registered("floor")), scen, group)
    oracle, oracle_borrowed = _references(side, other, tuple(registered("ceiling")), scen, group)
    ok, why = learned(values, floors) if floors else (None, "no floors registered")
    means = [float(np.mean(list(v.values()))) for v in floors.values() if v]
    ceiling = [float(np.mean(list(v.values()))) for v in oracle.values() if v]
    mean = float(np.mean(list(values.values())))
    score = normalised_score(mean, max(means), ceiling[0]) if means and ceiling else float("nan")
    return {
        "learned": ok,
        "learned_why": why,
        "normalised": score,
        "borrowed": [*floors_borrowed, *oracle_borrowed],
    }


def variant_rows(base: Side, variant: Side, method: str) -> list[dict]:
    """One row per scenario and group where both sides have ``method``'s runs, on the seeds both have; Holm over
    the rows' p (``p_holm``)."""
    rows = []
    for group in GROUPS:
        for scen in report_scenarios(pd.concat([base.df, variant.df])):
            a = per_seed(base.df, method, scen, group, "sum_median")
            b = per_seed(variant.df, method, scen, group, "sum_median")
            seeds = sorted(set(a) & set(b))
            if not seeds:
                continue
            _same_worlds(base, variant, method, scen, group, seeds)
            a, b = {s: a[s] for s in seeds}, {s: b[s] for s in seeds}
            r = paired_wilcoxon(b, a)
            rows.append(
                {
                    "scenario": scen,
                    "group": group,
                    "seeds": seeds,
                    "base_mean": r["mean_theirs"],
                    "variant_mean": r["mean_ours"],
                    **{k: r[k] for k in ("wins", "losses", "ties", "p", "min_p", "hl", "hl_low", "hl_high", "a12")},
                    "base": _side_cells(base, variant, a, scen, group),
                    "variant": _side_cells(variant, base, b, scen, group),
                }
            )
    for row, adj in zip(rows, holm([r["p"] for r in rows]), strict=True):
        row["p_holm"] = adj
    return rows


def _fmt(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}" if np.isfinite(x) else "n/a"


def _check(cells: dict) -> str:
    ok, why = cells["learned"], cells["learned_why"]
    if ok is None:
        return why if why.startswith("untestable") else f"untestable ({why})"
    return f"{'yes' if ok else 'no'} ({why})"


def variant_table(rows: list[dict], base: str, variant: str) -> list[str]:
    """The rows as a Markdown table, with the lines that say where a side's floors or oracle came from."""
    md = [
        f"| scenario, group | seeds | {base} | {variant} | {variant} - {base}: wins-losses, p (Holm p), "
        f"HL [95 % CI], A12 | floor check, {base} | floor check, {variant} | normalised, {base} / {variant} |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    notes = []
    for r in rows:
        cell = f"{scenario_label(r['scenario'])} {GROUP_LABEL[r['group']]}"
        tied = f" ({r['ties']} tied)" if r["ties"] else ""
        md.append(
            f"| {cell} | {len(r['seeds'])} | {_fmt(r['base_mean'])} | {_fmt(r['variant_mean'])} | "
            f"{r['wins']}-{r['losses']}{tied}, {_fmt(r['p'], 3)} ({_fmt(r['p_holm'], 3)}), {_fmt(r['hl'])} "
            f"[{_fmt(r['hl_low'])}, {_fmt(r['hl_high'])}], {_fmt(r['a12'])} | {_check(r['base'])} | "
            f"{_check(r['variant'])} | {_fmt(r['base']['normalised'])} / {_fmt(r['variant']['normalised'])} |"
        )
        for name, other, side in ((base, variant, r["base"]), (variant, base, r["variant"])):
            if side["borrowed"]:
                runs = " and ".join(label(m) for m in side["borrowed"])
                notes.append(f"- {cell}: {name} takes the runs of {runs} from {other}")
    return [*md, "", *notes]


def compare_folders(base: Path, variant: Path, method: str) -> list[str]:
    """``gim compare``'s text: the two folders' budgets, then the table (UserError, one line, for bad input)."""
    sides = []
    for folder in (base, variant):
        df = morl_frame(load_records(folder))
        sides.append(Side(folder.name or str(folder), df))
    if sides[0].name == sides[1].name:
        sides = [Side(str(base), sides[0].df), Side(str(variant), sides[1].df)]
    for side in sides:
        if method not in set(side.df.method):
            have = ", ".join(sorted(set(side.df.method))) or "none"
            raise UserError(f"{side.name} has no runs of {method} (its methods: {have})")
    rows = variant_rows(*sides, method)
    if not rows:
        raise UserError(f"{sides[0].name} and {sides[1].name} share no seed of {method} in any scenario and group")
    budgets = "; ".join(f"{s.name}: budget {', '.join(sorted(set(s.df.budget)))}" for s in sides)
    head = [
        f"{method}: {sides[1].name} against {sides[0].name}, sum of median rewards, paired by seed ({budgets}); "
        "Holm over the table's cells.",
        "",
    ]
    return head + variant_table(rows, sides[0].name, sides[1].name)
