"""`gim report`: assemble the records' statistics, verdicts and figures into HTML and Markdown.

Loading is :mod:`gim.evaluation.records`, figures :mod:`gim.evaluation.figures`,
claims and verdicts :mod:`gim.evaluation.claims` (pure functions over the
tables).  The report holds the paper's figures and tables, the learning
curves of both phases, the budget, seeds, code version and machine, the
rules that differ from the paper's, the floor check, and "Paper vs this run"
with one verdict per claim.  Missing methods or runs are named, never skipped.
"""

from __future__ import annotations

import base64
import platform
import subprocess
from pathlib import Path

import pandas as pd

from gim import __version__
from gim.errors import UserError
from gim.evaluation import figures
from gim.evaluation.claims import (
    GROUP_LABEL,
    GROUPS,
    OURS,
    floor_checks,
    learned_table,
    phase1_claims,
    phase2_claims,
    scenario_stats,
)
from gim.evaluation.records import (
    Records,
    add_hypervolume,
    has_runs,
    load_records,
    morl_frame,
    per_seed,
    records_from_mlflow,
    report_scenarios,
    scenario_label,
)
from gim.evaluation.sections import (
    LABEL,
    ceiling_table,
    extension_section,
    floor_table,
    interaction_section,
    objective_table,
    phase1_section,
    preference_table,
    refused_section,
    scenario_table,
)
from gim.evaluation.skill_tables import check_table, choice_table
from gim.evaluation.tracking import claim_id, log_statistics  # noqa: F401  (part of this module's interface)
from gim.morl.methods import method_key
from gim.morl.methods import methods as registered
from gim.morl.rules import RULES_VERSION, older_rules, rule_differences

__all__ = ["build_report", "load_records", "records_from_mlflow", "write_report", "LABEL"]

DEFINITIONS = [
    "Percentages: 100 (mean of GIM-MORL - mean of the comparator) / mean of the comparator, over the seeds both "
    "have; printed for the hypervolume (a ratio scale) where the comparator's mean is positive, and for the sum of "
    "median rewards only where the comparator's mean is positive and at least 10 % of the scenario's reward range; "
    "elsewhere n/a with the reason.",
    "Reward range: from the best floor's mean sum of median rewards to the best mean observed in that scenario and "
    "group; the scale-free figure is the difference of means divided by it.",
    "Attainable p: the Holm-adjusted p of a test if every test of its family reached the smallest exact Wilcoxon "
    "p its non-zero pairs allow (2 / 2^n); a claim resting on a test whose attainable p is at least 0.05 is "
    "untestable.",
    "p: the exact Wilcoxon signed-rank distribution (signs permuted over the non-zero differences, mid-ranks for "
    "ties), never the normal approximation. HL: the paired Hodges-Lehmann difference (median of the Walsh averages "
    "of the non-zero differences, the test's pairs) with its 95 % interval, approximate where Walsh averages tie "
    "(said beside it in the claims); A12: "
    "the Vargha-Delaney probability that a GIM-MORL run beats a comparator run (0.5: no effect).",
    "Holm families: the paper's claims hold the paper's methods only; each method's check against the floors is "
    "a family of its own.",
]


def paper_methods() -> tuple[str, ...]:
    """The paper's claims are about these; the floors are the project's."""
    return registered("paper")


def _code_version() -> str:
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty"],
            capture_output=True,
            text=True,
            timeout=5,
            cwd=Path(__file__).resolve().parent,
        )
        if out.returncode == 0:
            return f"{__version__} ({out.stdout.strip()})"
    except OSError:
        pass
    return __version__


def build_report(
    records: Records,
    compare: list[str],
    references: dict[str, list[float]],
    expected_seeds: list[int] | None = None,
    runs: Path | None = None,
) -> tuple[str, dict[str, bytes], dict]:
    """Markdown text, figures (name -> PNG, or GIF for a clip) and the result (claims, missing runs, statistics).

    ``runs``: the run folders the records came from; GIM-MORL's seed-0 runs that kept their policies give
    one clip per scenario (:mod:`gim.evaluation.clips`).
    """
    shown = [OURS] + [m for m in compare if m != OURS]
    figs: dict[str, bytes] = {}
    missing: list[str] = []
    df = morl_frame(records)
    budgets = sorted(set(df.budget)) if not df.empty else []
    if len(budgets) > 1:
        raise UserError(f"the records mix budgets ({', '.join(budgets)}); point --runs at one budget's runs")
    seeds = sorted(set(df.seed)) if not df.empty else sorted(set(records.skills.seed))
    md = header_section(df, budgets, seeds)
    md += refused_section(records.refused)
    md += interaction_section(records.morl, LABEL)
    md += phase1_section(records.skills, records.skill_curves, figs, missing)
    md += check_table(runs)
    claims = phase1_claims(records.skills)
    md += ["## Phase 2: policy coverage sets", ""]
    phase2 = {"stats": {}, "learned": {}, "claims": [], "dropped": [], "df": df}
    if df.empty:
        missing.append("phase 2: no runs of any method")
    else:
        want = expected_seeds if expected_seeds is not None else seeds
        phase2 = phase2_section(records, df, shown, references, want, runs, figs, missing)
        md += phase2["md"]
    claims += phase2["claims"]
    md += closing_sections(missing, phase2["dropped"], claims)
    result = {"claims": claims, "missing": missing, "stats": phase2["stats"], "learned": phase2["learned"]}
    return "\n".join(md), figs, {**result, "df": phase2["df"]}


def header_section(df: pd.DataFrame, budgets: list[str], seeds: list[int]) -> list[str]:
    """The title, budget, seeds, code version, machine and the rules that differ from the paper's."""
    md = [
        "# GIM-MORL reproduction report",
        "",
        f"- budget: {', '.join(budgets) or 'n/a'}",
        f"- seeds: {', '.join(map(str, seeds)) or 'n/a'} ({len(seeds)} runs)",
        f"- code version: gim-morl {_code_version()}",
        f"- machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}",
    ]
    run_rules = list(df.rules) if not df.empty else []
    md += [f"- differs from the paper: {line}" for line in rule_differences(run_rules)]
    old = older_rules(run_rules)
    if old:
        stale = {LABEL.get(m, m) for m, r in zip(df.method, run_rules, strict=True) if older_rules([r])}
        md.append(
            f"- **{old} of {len(run_rules)} runs were made under older comparison rules** (before rules version "
            f"{RULES_VERSION}: {', '.join(sorted(stale))}); their numbers are not the current rules' results"
        )
    return [*md, ""]


def missing_runs(df: pd.DataFrame, methods: list[str], want: list[int]) -> list[str]:
    """Per group and scenario, each method's seeds of ``want`` that have no run; one line for a scenario and
    group that no method (of any role) has runs in."""
    out = []
    for group in GROUPS:
        for scen in report_scenarios(df):
            if not has_runs(df, scen, group):
                out.append(f"{scenario_label(scen)} ({group}): no runs of any method")
                continue
            for m in methods:
                got = set(per_seed(df, m, scen, group, "sum_median"))
                lack = [s for s in want if s not in got]
                if lack:
                    out.append(f"{LABEL[m]} on {scenario_label(scen)} ({group}): missing seeds {lack}")
    return out


def phase2_section(records, df, shown, references, want, runs, figs, missing) -> dict:
    """Phase 2's figures, tables, clips, skill choices, floor check and extension; the statistics, the floor
    table (``learned``) and the claims.  ``missing`` gets :func:`missing_runs`."""
    paper = list(paper_methods())  # the claims and their Holm families: every paper method, whatever is shown
    df = add_hypervolume(df, references)
    floors = [f for f in registered("floor") if f in set(df.method)]
    ceilings = [c for c in registered("ceiling") if c in set(df.method)]
    reference_methods = [r for r in registered("reference") if r in set(df.method)]  # rows of their own, no claim
    missing += missing_runs(df, [*shown, *floors], want)
    stats = {
        (group, scen): scenario_stats(df, group, scen, paper, floors)
        for group in GROUPS
        for scen in report_scenarios(df)
    }
    learnt = learned_table(df, paper, floors)
    md: list[str] = []
    dropped: list[str] = []
    for group in GROUPS:
        md += group_figures(records, df, group, shown, floors, figs)
        rows = [*shown, *[f for f in [*reference_methods, *floors, *ceilings] if f not in shown]]
        md += scenario_table(df, group, rows, stats, dropped)
        beside = [f for f in [*reference_methods, *floors] if f not in shown]
        md += ceiling_table(df, group, [*shown, *beside], floors, ceilings)
        md += objective_table(df, group, rows)
        md += preference_table(df, group, rows)
    from gim.evaluation.clips import scenario_clips

    ours = set(df[df.method == OURS].scenario)
    lines, clips = scenario_clips(runs, [s for s in report_scenarios(df) if s in ours])
    md += lines
    figs.update(clips)
    md += choice_table(runs, LABEL)
    md += floor_table(learnt, df, floors)
    claims = phase2_claims(df, stats, learnt, paper, LABEL) + floor_checks(learnt, LABEL)
    md += extension_section(df, runs, figs)
    return {"md": md, "stats": stats, "learned": learnt, "claims": claims, "dropped": dropped, "df": df}


def group_figures(records, df, group: str, shown: list[str], floors: list[str], figs: dict) -> list[str]:
    """One group's median-reward and hypervolume figures, and its training curves when there are any; a group
    without runs draws nothing and says so in one line."""
    heading = [f"### {GROUP_LABEL[group].capitalize()} scenarios", ""]
    drawn = figures.group_scenarios(df, group)
    if not drawn:
        return [*heading, f"No runs in the {GROUP_LABEL[group]} group: no figures.", ""]
    absent = [scenario_label(s) for s in report_scenarios(df) if s not in drawn]
    if absent:
        heading += [f"No runs on {', '.join(absent)} in this group: not drawn.", ""]
    prefs = records.morl[0]["test_preferences"]
    plotted = [*shown, *[f for f in floors if f not in shown]]
    figs[f"median_{group}"] = figures.median_reward_figure(df, group, plotted, prefs, LABEL)
    figs[f"hv_{group}"] = figures.hypervolume_figure(df, group, plotted, LABEL)
    md = [
        *heading,
        f"![median reward](figures/median_{group}.png)",
        "",
        f"![hypervolume](figures/hv_{group}.png)",
        "",
    ]
    curves = records.train_curves
    if not curves.empty and not curves[curves.group == group].empty:
        figs[f"train_{group}"] = figures.training_curves_figure(curves, group, shown, LABEL)
        md += [
            "Training return per episode, scalarised for every method with the mean of the test "
            "preferences (each method trains at preferences of its own choosing), moving mean of 10; "
            "mean over seeds, band: one standard deviation.  Has the budget been long enough?",
            "",
            f"![training curves](figures/train_{group}.png)",
            "",
        ]
    return md


def closing_sections(missing: list[str], dropped: list[str], claims: list[dict]) -> list[str]:
    """What is missing, "Paper vs this run" (one verdict per claim) and the definitions."""
    md = ["## Missing methods and runs", ""]
    md += [f"- {m}" for m in missing] if missing else ["None: every expected method and seed is present."]
    md += [f"- {d}" for d in dropped]
    md += [
        "",
        "## Paper vs this run",
        "",
        "| the paper's claim | this run | verdict | why |",
        "| --- | --- | --- | --- |",
    ]
    md += [f"| {c['claim']} | {c['measured']} | {c['verdict']} | {c['reason']} |" for c in claims]
    return [*md, "", "## Definitions", "", *[f"- {d}" for d in DEFINITIONS], ""]


def write_report(md: str, figs: dict[str, bytes], out: Path) -> tuple[Path, Path]:
    """``report.md`` (figures beside it) and a self-contained ``report.html`` (markdown-it, figures inlined)."""
    import html

    from markdown_it import MarkdownIt

    out.mkdir(parents=True, exist_ok=True)
    (out / "figures").mkdir(exist_ok=True)
    kind = {name: "gif" if data[:4] == b"GIF8" else "png" for name, data in figs.items()}  # a clip is a GIF
    for name, data in figs.items():
        (out / "figures" / f"{name}.{kind[name]}").write_bytes(data)
    (out / "report.md").write_text(md)
    inlined = md
    for name, data in figs.items():
        k = kind[name]
        inlined = inlined.replace(f"(figures/{name}.{k})", f"(data:image/{k};base64,{base64.b64encode(data).decode()})")
    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(inlined)
    style = (
        "body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:3px 6px;font-size:12px}img{max-width:100%}"
    )
    (out / "report.html").write_text(
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape('GIM-MORL report')}</title>"
        f"<style>{style}</style></head><body>{body}</body></html>"
    )
    return out / "report.html", out / "report.md"


def seed_range(text: str) -> list[int]:
    """``0-5`` -> ``[0, ..., 5]``, ``3`` -> ``[3]`` (UserError, one line, for anything else)."""
    try:
        a, _, b = text.partition("-")
        lo, hi = int(a), int(b or a)
    except ValueError as exc:
        raise UserError(f"bad --seeds '{text}'; write a range like 0-5") from exc
    if lo < 0 or hi < lo:
        raise UserError(f"bad --seeds '{text}': a range runs upwards from 0, like {min(lo, hi)}-{max(lo, hi)}")
    return list(range(lo, hi + 1))


def make_report(
    compare: str, runs: Path | None, experiment: str | None, out: Path | None, seeds: str | None, overrides: list[str]
) -> tuple[Path, Path, dict, Records]:
    """``gim report``: the records (a runs folder, or an MLflow experiment), the report written to ``out``
    (default ``<runs>/report``, else ``<runs_dir>/report``) and logged as an MLflow run; returns the HTML and
    Markdown paths, the result and the records."""
    import tempfile

    from gim.config import compose
    from gim.envs.scenarios import scenarios
    from gim.runs import check_writable

    names = (method_key(m, "--compare", hide=(OURS,)) for m in compare.split(",") if m.strip())
    methods = list(dict.fromkeys(names))  # case-folded, once each
    if not methods:
        raise UserError("--compare is empty; name methods like ols,tlo,im-morl")
    cfg = compose(overrides)
    if runs is not None and not any(o.startswith("runs_dir=") for o in overrides):
        cfg.runs_dir = str(runs)  # --runs alone: the report, its MLflow store and artifacts go with those records
    references = {s: list(compose([f"scenario={s}"]).scenario.hv_reference) for s in scenarios()}
    expected = seed_range(seeds) if seeds else None
    if experiment:
        source = records_from_mlflow(experiment, cfg.runs_dir, Path(tempfile.mkdtemp(prefix="gim-records-")))
    else:
        source = runs or Path(cfg.runs_dir)
    records = load_records(source)
    md, figs, result = build_report(records, methods, references, expected, runs=source)
    target = out or (Path(cfg.runs_dir) / "report")
    check_writable(target, "--out")
    html, mdfile = write_report(md, figs, target)
    inputs = {
        "records": experiment and f"mlflow experiment {experiment}" or str(Path(source).resolve()),
        "compare": ",".join(methods),
        "seeds": seeds or "as found",
        "out": str(Path(target).resolve()),
        "budgets": ",".join(sorted(set(result["df"].budget))) if not result["df"].empty else "n/a",
        "runs_dir": str(cfg.runs_dir),
    }
    log_statistics(result, target, cfg.experiment, cfg.runs_dir, records.morl, inputs)
    return html, mdfile, result, records
