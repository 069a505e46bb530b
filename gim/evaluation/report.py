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

import numpy as np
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
    skill_table,
)
from gim.evaluation.records import (
    Records,
    add_hypervolume,
    load_records,
    morl_frame,
    per_seed,
    records_from_mlflow,
    report_scenarios,
    scenario_label,
)
from gim.evaluation.skill_tables import check_table, choice_table
from gim.metrics import normalised_score
from gim.morl.methods import label as _label
from gim.morl.methods import methods as registered
from gim.morl.rules import RULES_VERSION, older_rules, rule_differences
from gim.skills.rewards import SKILL_NAMES

__all__ = ["build_report", "load_records", "method_key", "records_from_mlflow", "write_report", "LABEL"]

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


class _Labels(dict):
    """Method name -> the label its registry entry gives (``conf/method/<name>.yaml``)."""

    def __missing__(self, key: str) -> str:
        return _label(key)


LABEL = _Labels()


def paper_methods() -> tuple[str, ...]:
    """The paper's claims are about these; the floors are the project's."""
    return registered("paper")


def method_key(name: str) -> str:
    """``im-morl`` / ``IM-MORL`` / ``im_morl`` -> ``im_morl``."""
    key = name.strip().lower().replace("-", "_")
    if key not in registered():
        valid = ", ".join(m.replace("_", "-") for m in registered() if m != OURS)
        raise UserError(f"unknown method '{name}' in --compare; valid: {valid}")
    return key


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


def _fmt(x, d: int = 2) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{d}f}"


def _ci(r: dict) -> str:
    return f"{_fmt(r['hl'])} [{_fmt(r['hl_low'])}, {_fmt(r['hl_high'])}]"


def _phase1(sk: pd.DataFrame, curves: pd.DataFrame, figs: dict, missing: list[str]) -> list[str]:
    md = ["## Phase 1: generic skills (GIME vs random)", ""]
    if sk.empty:
        missing.append("phase 1: no skill-learning runs")
        return md + ["No skill-learning runs were found.", ""]
    for s in ("gime", "random"):
        if s not in set(sk.sampler):
            missing.append(f"phase 1: no runs of the {s} sampler")
    figs["skills_success"] = figures.skill_boxplots(sk, "success", "Skill success ratio (last cycles), over runs")
    figs["skills_exploration"] = figures.skill_boxplots(sk, "exploration", "Skill exploration ratio, over runs")
    md += ["![skill success](figures/skills_success.png)", "", "![skill exploration](figures/skills_exploration.png)"]
    if not curves.empty:
        figs["skills_curves"] = figures.skill_curves_figure(curves)
        md += ["", "Success of each skill by cycle (mean over seeds, band: one standard deviation):", ""]
        md += ["![skill learning curves](figures/skills_curves.png)"]
    md += [
        "",
        "| skill | GIME success | random success | p (Wilcoxon) | Holm p (10 skills) | attainable p | HL [95 % CI] "
        "| A12 | pairs | GIME explored | random explored |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    table = skill_table(sk)
    for skill in SKILL_NAMES:
        g = sk[(sk.sampler == "gime") & (sk.skill == skill)]
        r = sk[(sk.sampler == "random") & (sk.skill == skill)]
        t = table.get(skill)
        stats = (
            f"{_fmt(t['p'], 3)} | {_fmt(t['p_holm'], 3)} | {_fmt(t['attainable_p'], 3)} | {_ci(t)} | "
            f"{_fmt(t['a12'])} | {t['n_pairs']}"
            if t
            else "| | | | |"
        )
        md.append(
            f"| {skill} | {_fmt(g.success.mean())} ± {_fmt(g.success.std())} | {_fmt(r.success.mean())} ± "
            f"{_fmt(r.success.std())} | {stats} | {_fmt(g.exploration.mean())} | {_fmt(r.exploration.mean())} |"
        )
    return md + [""]


def _extension_section(df, runs, figs) -> list[str]:
    """The project's extensions (``role: extension``) against GIM-MORL, and their drift detection: not the paper's."""
    from gim.evaluation import extension

    md: list[str] = []
    for ext in [m for m in registered("extension") if m in set(df.method)]:
        md += [
            f"## Beyond the paper: {LABEL[ext]} against GIM-MORL (the project's extension, not the paper's claim)",
            "",
            "Paired by seed, two-sided Wilcoxon, Holm over this extension's own family (every scenario x group of "
            'one metric); the verdict reads "better than GIM-MORL" by the report\'s rules.',
            "",
            "| group | scenario | metric | mean ext. | mean GIM-MORL | Holm p (attainable) | HL [95 % CI] | A12 "
            "| verdict | why |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        cells = [(g, s) for g in GROUPS for s in report_scenarios(df)]
        comp = extension.reward_comparison(df, ext, cells)
        for col, name in (("sum_median", "sum of median rewards"), ("hv", "normalised HV")):
            for r in comp[col]:
                md.append(
                    f"| {GROUP_LABEL[r['group']]} | {scenario_label(r['scenario'])} | {name} | "
                    f"{_fmt(r['mean_ours'], 3)} | {_fmt(r['mean_theirs'], 3)} | {_fmt(r['p_holm'], 3)} "
                    f"({_fmt(r['attainable_p'], 3)}) | {_fmt(r['hl'], 3)} [{_fmt(r['hl_low'], 3)}, "
                    f"{_fmt(r['hl_high'], 3)}] | {_fmt(r['a12'])} | {r['verdict']} | {r['reason']} |"
                )
        rows = extension.detection_table(runs, ext, report_scenarios(df))
        md += [
            "",
            "Drift detection (`drift.json`): per layout move, the episodes until the first alarm before the next "
            "move; missed moves, beside the share a detector alarming *at random at the same rate* would miss "
            "(chance); alarms per 100 episodes (in the stationary group every one is false).  Mean ± std over "
            "seeds.  The agent's delay runs to the first block that acted on the alarm (alarms are handled when "
            "a block ends).  Shift p: a circular-shift permutation test of the alarm times against the move times "
            "(the alarm sequence shifted by every offset; pooled over seeds): a small p says the alarms follow the "
            "moves more often than their timing alone would.",
            "",
            "| group | scenario | seeds | layout moves (every) | missed (chance) | detector delay (episodes) "
            "| agent delay (episodes) | shift p | false alarms / 100 | alarms / 100 |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for r in rows:
            delay = "n/a" if np.isnan(r["delay_mean"]) else f"{_fmt(r['delay_mean'], 1)} ± {_fmt(r['delay_std'], 1)}"
            false = (
                "n/a"
                if np.isnan(r["false_per_100_mean"])
                else f"{_fmt(r['false_per_100_mean'], 2)} ± {_fmt(r['false_per_100_std'], 2)}"
            )
            missed = (
                "n/a"
                if not r["moves"]
                else f"{r['missed']} of {r['moves']} ({_fmt(100 * r['missed_share'], 0)} %; chance "
                f"{_fmt(100 * r['chance_missed'], 0)} %)"
            )
            moves = f"{r['moves']} (every {r['gap']})" if r["moves"] else "0"
            agent = (
                "n/a"
                if np.isnan(r["agent_delay_mean"])
                else f"{_fmt(r['agent_delay_mean'], 1)} ± {_fmt(r['agent_delay_std'], 1)}"
            )
            md.append(
                f"| {GROUP_LABEL[r['group']]} | {scenario_label(r['scenario'])} | {len(r['seeds'])} | {moves} | "
                f"{missed} | {delay} | {agent} | {_fmt(r['shift_p'], 3)} | {false} | {_fmt(r['alarms_per_100'], 2)} |"
            )
            key = f"drift_{r['scenario']}_{r['group']}"
            figs[key] = extension.stream_figure(r, scenario_label(r["scenario"]))
        if not rows:
            md.append("| (no run folder with drift.json: pass --runs) | | | | | | | | | |")
        md += (
            [""]
            + [f"![drift {r['scenario']} {r['group']}](figures/drift_{r['scenario']}_{r['group']}.png)" for r in rows]
            + [""]
        )
    return md


def _scenario_table(df, group, methods, stats, dropped) -> list[str]:
    md = [
        "| scenario | method | sum of median rewards | normalised HV | SMR: Holm p (attainable) | SMR: HL [95 % CI] "
        "| SMR: A12 | SMR: gain | SMR: scale-free | HV: Holm p (attainable) | HV: A12 | HV: gain |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for scen in report_scenarios(df):
        st = stats[(group, scen)]
        for m in methods:
            part = df[(df.method == m) & (df.scenario == scen) & (df.group == group)]
            if part.empty:
                md.append(f"| {scenario_label(scen)} | {LABEL[m]} | missing | missing |" + " |" * 8)
                continue
            cells = [""] * 8
            a, b = st["sum_median"].get(m), st["hv"].get(m)
            if m != OURS and a is not None:
                cells = [
                    f"{_fmt(a['p_holm'], 3)} ({_fmt(a['attainable_p'], 3)})",
                    _ci(a),
                    _fmt(a["a12"]),
                    f"{_fmt(a['pct'], 1)} %" if np.isfinite(a["pct"]) else f"n/a: {a['pct_why']}",
                    _fmt(a["scale_free"], 3),
                    f"{_fmt(b['p_holm'], 3)} ({_fmt(b['attainable_p'], 3)})",
                    _fmt(b["a12"]),
                    f"{_fmt(b['pct'], 1)} %" if np.isfinite(b["pct"]) else f"n/a: {b['pct_why']}",
                ]
                if a["dropped_seeds"]:
                    dropped.append(
                        f"{LABEL[m]} vs GIM-MORL on {scenario_label(scen)} ({group}): seeds {a['dropped_seeds']} "
                        "lack a partner and were dropped"
                    )
            md.append(
                f"| {scenario_label(scen)} | {LABEL[m]} | {_fmt(part.sum_median.mean())} ± "
                f"{_fmt(part.sum_median.std())} | "
                f"{_fmt(part.hv.mean(), 3)} ± {_fmt(part.hv.std(), 3)} | " + " | ".join(cells) + " |"
            )
        span = st["range"]
        md.append(f"| {scenario_label(scen)} | (reward range) | {_fmt(span)} |" + " |" * 9)
    return md + [""]


def _ceiling_table(df, group, methods, floors, ceilings) -> list[str]:
    """Per scenario: each method's normalised score, (mean - best floor mean) / (oracle mean - best floor mean)."""
    if not ceilings:
        return ["No oracle runs (`method=oracle`): no normalised scores.", ""]
    oracle = ceilings[0]
    md = [
        f"Against the ceiling ({LABEL[oracle]}: a scripted planner that knows the objects): normalised score = "
        "(method - best floor) / (oracle - best floor) of the mean sums of median rewards; 0 is the better floor, "
        "1 the oracle.",
        "",
        "| scenario | method | sum of median rewards | best floor | oracle | normalised score |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for scen in report_scenarios(df):
        part = df[(df.scenario == scen) & (df.group == group)]
        mean = {
            m: float(part[part.method == m].sum_median.mean()) for m in [*methods, oracle] if (part.method == m).any()
        }
        if oracle not in mean:
            md.append(f"| {scenario_label(scen)} | (no oracle runs) | | | | |")
            continue
        fl = [mean[f] for f in floors if f in mean]
        best = max(fl) if fl else float("nan")
        for m in methods:
            if m in mean:
                score = normalised_score(mean[m], best, mean[oracle])
                md.append(
                    f"| {scenario_label(scen)} | {LABEL[m]} | {_fmt(mean[m])} | {_fmt(best)} | {_fmt(mean[oracle])} "
                    f"| {_fmt(score, 3)} |"
                )
    return md + [""]


def _floor_table(learnt: dict, df: pd.DataFrame, floors: list[str]) -> list[str]:
    if not floors:
        return [
            "## Floors",
            "",
            "No floor runs (random_skills, random_actions): no method can be said to have learned.",
            "",
        ]
    md = [
        "## Floors: did each method learn?",
        "",
        "A method learned in a scenario and group if it beats both floors ("
        + ", ".join(LABEL[f] for f in floors)
        + ") with Holm p < 0.05; where that test cannot reach 0.05 it is untestable. A comparison of two methods "
        "is untestable for that reason only when neither learned.",
        "",
        "| group | scenario | method | sum of median rewards | "
        + " | ".join(f"{LABEL[f]}" for f in floors)
        + " | learned | why |",
        "| --- | --- | --- | --- | " + " | ".join("---" for _ in floors) + " | --- | --- |",
    ]
    for (group, scen, m), (ok, why) in sorted(
        learnt.items(), key=lambda kv: (GROUPS.index(kv[0][0]), kv[0][1], kv[0][2])
    ):
        ours = per_seed(df, m, scen, group, "sum_median")
        cells = []
        for f in floors:
            theirs = per_seed(df, f, scen, group, "sum_median")
            pairs = sorted(set(ours) & set(theirs))
            ahead = sum(ours[k] > theirs[k] for k in pairs)
            mean = np.mean([theirs[k] for k in pairs]) if pairs else float("nan")
            cells.append(f"{_fmt(mean)}; ahead on {ahead} of {len(pairs)}")
        verdict = "untestable" if ok is None else ("yes" if ok else "**no**")
        md.append(
            f"| {GROUP_LABEL[group]} | {scenario_label(scen)} | {LABEL[m]} | {_fmt(np.mean(list(ours.values())))} | "
            + " | ".join(cells)
            + f" | {verdict} | {why} |"
        )
    return md + [""]


def refused_section(refused: list[tuple[str, str]]) -> list[str]:
    """The records the report did not use, each with its reason (none: no section)."""
    if not refused:
        return []
    md = [
        "## Records refused",
        "",
        f"{len(refused)} run record(s) were not used: every number below is made without them.",
        "",
        "| record | why |",
        "| --- | --- |",
    ]
    return md + [f"| {path} | {why.replace('|', '/')} |" for path, why in refused] + [""]


def interaction_section(summaries: list[dict], labels: dict) -> list[str]:
    """Every method's interaction with the world per run (``summary.json``'s ``env_episodes_used`` and
    ``control_steps_used``): mean over its runs, with the range of control steps."""
    rows: dict[str, list[dict]] = {}
    for r in summaries:
        if isinstance(r.get("env_episodes_used"), dict) and isinstance(r.get("control_steps_used"), dict):
            rows.setdefault(str(r["method"]), []).append(r)
    if not rows:
        return []
    md = [
        "### Interaction with the world (per run)",
        "",
        "| method | runs | training episodes | bookkeeping episodes | test episodes | training control steps "
        "(min-max) | test control steps (min-max) |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in sorted(rows, key=lambda m: labels[m]):
        rs = rows[m]
        ep = {k: np.mean([r["env_episodes_used"].get(k, 0) for r in rs]) for k in ("train", "bookkeeping", "test")}
        st = {k: [r["control_steps_used"].get(k, 0) for r in rs] for k in ("train", "test")}
        md.append(
            f"| {labels[m]} | {len(rs)} | {ep['train']:.0f} | {ep['bookkeeping']:.0f} | {ep['test']:.0f} | "
            f"{np.mean(st['train']):.0f} ({min(st['train'])}-{max(st['train'])}) | "
            f"{np.mean(st['test']):.0f} ({min(st['test'])}-{max(st['test'])}) |"
        )
    md += [
        "",
        "Every learner plays the same training episodes (OLS's and TLO's value estimates are part of their "
        "blocks); the floors learn nothing and play no training phase.",
        "",
    ]
    return md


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
    paper = list(paper_methods())  # the claims and their Holm families: every paper method, whatever is shown
    md: list[str] = []
    figs: dict[str, bytes] = {}
    claims: list[dict] = []
    missing: list[str] = []
    dropped: list[str] = []
    df = morl_frame(records)
    budgets = sorted(set(df.budget)) if not df.empty else []
    if len(budgets) > 1:
        raise UserError(f"the records mix budgets ({', '.join(budgets)}); point --runs at one budget's runs")
    seeds = sorted(set(df.seed)) if not df.empty else sorted(set(records.skills.seed))
    md += [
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
    md += [""]
    md += refused_section(records.refused)
    md += interaction_section(records.morl, LABEL)
    md += _phase1(records.skills, records.skill_curves, figs, missing)
    md += check_table(runs)
    claims += phase1_claims(records.skills)

    md += ["## Phase 2: policy coverage sets", ""]
    stats: dict = {}
    learnt: dict = {}
    if df.empty:
        missing.append("phase 2: no runs of any method")
    else:
        df = add_hypervolume(df, references)
        floors = [f for f in registered("floor") if f in set(df.method)]
        ceilings = [c for c in registered("ceiling") if c in set(df.method)]
        want = expected_seeds if expected_seeds is not None else seeds
        for group in GROUPS:
            for scen in report_scenarios(df):
                for m in [*shown, *floors]:
                    got = set(per_seed(df, m, scen, group, "sum_median"))
                    lack = [s for s in want if s not in got]
                    if lack:
                        missing.append(f"{LABEL[m]} on {scenario_label(scen)} ({group}): missing seeds {lack}")
                stats[(group, scen)] = scenario_stats(df, group, scen, paper, floors)
        learnt = learned_table(df, paper, floors)
        prefs = records.morl[0]["test_preferences"]
        plotted = [*shown, *[f for f in floors if f not in shown]]
        for group in GROUPS:
            figs[f"median_{group}"] = figures.median_reward_figure(df, group, plotted, prefs, LABEL)
            figs[f"hv_{group}"] = figures.hypervolume_figure(df, group, plotted, LABEL)
            md += [
                f"### {GROUP_LABEL[group].capitalize()} scenarios",
                "",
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
            md += _scenario_table(
                df, group, [*shown, *[f for f in [*floors, *ceilings] if f not in shown]], stats, dropped
            )
            md += _ceiling_table(df, group, [*shown, *[f for f in floors if f not in shown]], floors, ceilings)
        from gim.evaluation.clips import scenario_clips

        ours = set(df[df.method == OURS].scenario)
        lines, clips = scenario_clips(runs, [s for s in report_scenarios(df) if s in ours])
        md += lines
        figs.update(clips)
        md += choice_table(runs, LABEL)
        md += _floor_table(learnt, df, floors)
        claims += phase2_claims(df, stats, learnt, paper, LABEL)
        claims += floor_checks(learnt, LABEL)
        md += _extension_section(df, runs, figs)
    md += ["## Missing methods and runs", ""]
    md += [f"- {m}" for m in missing] if missing else ["None: every expected method and seed is present."]
    md += [f"- {d}" for d in dropped]
    md += [
        "",
        "## Paper vs this run",
        "",
        "| the paper's claim | this run | verdict | why |",
        "| --- | --- | --- | --- |",
    ]
    for c in claims:
        md.append(f"| {c['claim']} | {c['measured']} | {c['verdict']} | {c['reason']} |")
    md += ["", "## Definitions", ""] + [f"- {d}" for d in DEFINITIONS] + [""]
    return "\n".join(md), figs, {"claims": claims, "missing": missing, "stats": stats, "learned": learnt, "df": df}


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


def _key(*parts: str) -> str:
    """An MLflow-safe metric or tag name."""
    import re

    return re.sub(r"[^A-Za-z0-9_./ -]", "_", "/".join(parts))


def claim_id(claim: str) -> str:
    """A claim's stable MLflow key: its wording, lower case, ``:`` as ``/`` and anything else not a letter or a
    digit as ``_`` (``stationary TS: GIM-MORL above IM-MORL`` -> ``stationary_ts/gim_morl_above_im_morl``)."""
    import re

    parts = [re.sub(r"[^a-z0-9]+", "_", p.lower()).strip("_") for p in claim.split(":")]
    return "/".join(p for p in parts if p)[:240]


def log_statistics(
    result: dict,
    folder: Path,
    experiment: str,
    runs_dir: str,
    summaries: list[dict],
    inputs: dict | None = None,
) -> str:
    """One MLflow run holding the report: its inputs as params, the code's provenance as tags, statistics and
    floor tests as metrics, verdicts as tags keyed by :func:`claim_id`, tables, the report folder.

    It lists the run ids it summarised (artifact ``summarised_runs.json``, tag ``gim.summarised_runs``), and each
    summarised run that knows its MLflow run id gets a tag of its own for this report,
    ``gim.report.<report run id>``, so a later report adds a link and never overwrites one.  Returns the report
    run's id.
    """
    import mlflow

    from gim.tracking import ensure_experiment, provenance

    exp = ensure_experiment(experiment, runs_dir)
    df = result["df"]
    metrics: dict[str, float] = {}
    per_method = []
    if not df.empty:
        for (scen, group, m), part in df.groupby(["scenario", "group", "method"]):
            for col, name in (("sum_median", "smr"), ("hv", "hv")):
                mean, sd = float(part[col].mean()), float(part[col].std(ddof=1)) if len(part) > 1 else 0.0
                metrics[_key(group, scen, m, name, "mean")] = mean
                metrics[_key(group, scen, m, name, "std")] = sd
            per_method.append(
                {
                    "group": group,
                    "scenario": scen,
                    "method": m,
                    "runs": int(len(part)),
                    "smr_mean": float(part.sum_median.mean()),
                    "smr_std": float(part.sum_median.std(ddof=1)) if len(part) > 1 else 0.0,
                    "hv_mean": float(part.hv.mean()),
                    "hv_std": float(part.hv.std(ddof=1)) if len(part) > 1 else 0.0,
                }
            )
    comparisons = []
    for (group, scen), st in result["stats"].items():
        for col, name in (("sum_median", "smr"), ("hv", "hv")):
            for m, r in st[col].items():
                row = {"group": group, "scenario": scen, "metric": name, "method": m}
                for k in ("p", "p_holm", "attainable_p", "hl", "hl_low", "hl_high", "a12", "pct", "scale_free"):
                    v = float(r.get(k, float("nan")))
                    row[k] = v
                    if np.isfinite(v):
                        metrics[_key(group, scen, "gim_morl_vs_" + m, name, k)] = v
                row["n_pairs"] = int(r["n_pairs"])
                comparisons.append(row)
    floors = []
    for (group, scen, m), (ok, why) in sorted(result.get("learned", {}).items()):
        floors.append({"group": group, "scenario": scen, "method": m, "learned": _learned_word(ok), "why": why})
        if ok is not None:
            metrics[_key(group, scen, m, "learned")] = float(bool(ok))
    summarised = sorted({s["mlflow_run_id"] for s in summaries if s.get("mlflow_run_id")})
    tags = {"phase": "report", **provenance(), "gim.summarised_runs": str(len(summarised))}
    for c in result["claims"]:
        tags[_key("verdict", claim_id(c["claim"]))] = f"{c['verdict']}: {c['claim']}"[:5000]
    with mlflow.start_run(experiment_id=exp, run_name="report", tags=tags) as run:
        if inputs:
            mlflow.log_params({k: str(v)[:500] for k, v in inputs.items()})
        for k in range(0, len(metrics), 500):
            mlflow.log_metrics(dict(list(metrics.items())[k : k + 500]))
        mlflow.log_dict({"run_ids": summarised}, "summarised_runs.json")
        mlflow.log_table(
            pd.DataFrame(floors, columns=["group", "scenario", "method", "learned", "why"]), "tables/floors.json"
        )
        mlflow.log_table(pd.DataFrame(per_method), "tables/methods.json")
        mlflow.log_table(pd.DataFrame(comparisons), "tables/comparisons.json")
        claims = pd.DataFrame([{k: c[k] for k in ("claim", "measured", "verdict", "reason")} for c in result["claims"]])
        mlflow.log_table(claims, "tables/claims.json")
        mlflow.log_artifacts(str(folder), artifact_path="report")
        run_id = run.info.run_id
    client = mlflow.tracking.MlflowClient()
    for rid in summarised:
        try:
            client.set_tag(rid, f"gim.report.{run_id}", "summarised")
        except Exception:  # a run recorded in another store: the link is skipped, the report stands
            continue
    return run_id


def _learned_word(ok: bool | None) -> str:
    return "untestable" if ok is None else ("yes" if ok else "no")
