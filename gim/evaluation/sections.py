"""The report's sections other than the figures: phase 1's table, the tables of each scenario and group, the
ceiling's normalised scores, what each method gathers per objective, the floor check, the interaction, the
refused records and the extension (each a list of Markdown lines, from the records' tables)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from gim.evaluation import figures
from gim.evaluation.claims import (
    GROUP_LABEL,
    GROUPS,
    OURS,
    skill_table,
)
from gim.evaluation.records import (
    has_runs,
    per_seed,
    report_scenarios,
    scenario_label,
    scenario_objectives,
)
from gim.metrics import normalised_score
from gim.morl.methods import label as _label
from gim.morl.methods import methods as registered
from gim.skills.rewards import SKILL_NAMES


class MethodLabels(dict):
    """Method name -> the label its registry entry gives (``conf/method/<name>.yaml``)."""

    def __missing__(self, key: str) -> str:
        return _label(key)


LABEL = MethodLabels()


def _fmt(x, digits: int = 2) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{digits}f}"


def _ci(r: dict) -> str:
    return f"{_fmt(r['hl'])} [{_fmt(r['hl_low'])}, {_fmt(r['hl_high'])}]"


def phase1_section(sk: pd.DataFrame, curves: pd.DataFrame, figs: dict, missing: list[str]) -> list[str]:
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


def extension_section(df, runs, figs) -> list[str]:
    """The project's extensions (``role: extension``) against GIM-MORL, and their drift detection, then the
    reference methods (``role: reference``, e.g. CAPQL) against GIM-MORL: none of them in the paper's claims."""
    from gim.evaluation import extension

    md: list[str] = []
    beside = [(m, "extension") for m in registered("extension")] + [(m, "reference") for m in registered("reference")]
    for ext, role in [(m, r) for m, r in beside if m in set(df.method)]:
        title = (
            f"## Beyond the paper: {LABEL[ext]} against GIM-MORL (the project's extension, not the paper's claim)"
            if role == "extension"
            else f"## Beside the paper: {LABEL[ext]} against GIM-MORL (a reference method, not the paper's claim)"
        )
        settings = extension.detector_settings(runs, ext) if role == "extension" else []
        md += [
            title,
            "",
            *(
                [f"Detector settings (the runs' `method.drift`): {'; '.join(f'`{x}`' for x in settings)}.", ""]
                if settings
                else []
            ),
            f"Paired by seed, two-sided Wilcoxon, Holm over {LABEL[ext]}'s own family (every scenario x group of "
            f'one metric); the verdict reads "{LABEL[ext]} better than GIM-MORL" by the report\'s rules.',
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
        if role == "reference":
            md.append("")
            continue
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


def scenario_table(df, group, methods, stats, dropped) -> list[str]:
    md = [
        "| scenario | method | sum of median rewards | normalised HV | SMR: Holm p (attainable) | SMR: HL [95 % CI] "
        "| SMR: A12 | SMR: gain | SMR: scale-free | HV: Holm p (attainable) | HV: A12 | HV: gain |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for scen in report_scenarios(df):
        if not has_runs(df, scen, group):  # one line, not one per method
            md.append(f"| {scenario_label(scen)} | no runs of any method | missing | missing |" + " |" * 8)
            continue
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


def ceiling_table(df, group, methods, floors, ceilings) -> list[str]:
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
            none = "no runs of any method" if part.empty else "(no oracle runs)"
            md.append(f"| {scenario_label(scen)} | {none} | | | | |")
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


def floor_table(learnt: dict, df: pd.DataFrame, floors: list[str]) -> list[str]:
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


def objective_names(scenario: str, n: int) -> list[str]:
    """A scenario's objective names in the order of its reward vector (``objective 1`` ... for an unknown one)."""
    names = list(scenario_objectives(scenario) or ())
    return names if len(names) == n else [f"objective {i + 1}" for i in range(n)]


def objective_means(points: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per objective, over runs: the mean, minimum and maximum of each run's test return averaged over its test
    preferences (``points``: one array per run, a row per test preference, a column per objective)."""
    per_run = np.asarray([np.asarray(p, dtype=float).mean(axis=0) for p in points])
    return per_run.mean(axis=0), per_run.min(axis=0), per_run.max(axis=0)


def objective_table(df: pd.DataFrame, group: str, methods: list[str]) -> list[str]:
    """Per scenario, what each method's test episodes gather objective by objective (a sum of scalarised
    medians can hide a trade: victims found at the price of fire entered)."""
    part = df[df.group == group]
    if part.empty:
        return []
    md: list[str] = []
    for scen in report_scenarios(part):
        rows = part[part.scenario == scen]
        shown = [m for m in methods if (rows.method == m).any()]
        if not shown:
            continue
        names = objective_names(scen, np.asarray(rows.points.iloc[0]).shape[1])
        md += [
            f"| {scenario_label(scen)}: method | seeds | " + " | ".join(names) + " |",
            "| --- | --- | " + " | ".join("---" for _ in names) + " |",
        ]
        for m in shown:
            pts = list(rows[rows.method == m].points)
            mean, low, high = objective_means(pts)
            cells = [f"{_fmt(a)} ({_fmt(b)} to {_fmt(c)})" for a, b, c in zip(mean, low, high, strict=True)]
            md.append(f"| {LABEL[m]} | {len(pts)} | " + " | ".join(cells) + " |")
        md.append("")
    intro = (
        "What the test episodes gather, objective by objective: each run's mean test return per objective, "
        "averaged over its test preferences; the mean over the seeds, with the lowest and highest seed."
    )
    return [intro, "", *md] if md else []


def preference_table(df: pd.DataFrame, group: str, methods: list[str]) -> list[str]:
    """Per scenario, whether each method's behaviour follows the preference (:func:`gim.metrics.preference_response`
    per run): the mean over the seeds with the lowest and highest, how many seeds are above 0, and the exact
    two-sided signed-rank p of the seeds' responses against 0 (uncorrected: a description, no verdict).  A method
    whose response is near 0 where the oracle's is high has returns that do not follow the trade-off the front
    offers.  Records without test preferences (or with a preference per row that does not match their returns) are
    left out and named under the table."""
    from gim.metrics import preference_response
    from gim.stats import exact_signed_rank_p

    part = df[df.group == group]
    md: list[str] = []
    for scen in report_scenarios(part):
        rows = part[(part.scenario == scen) & part.method.isin(methods)]
        pairs = zip(rows.preferences, rows.points, strict=True)
        keep = np.array([np.size(w) > 0 and np.shape(w) == np.shape(p) for w, p in pairs], dtype=bool)
        left = [f"{LABEL[m]} seed {s}" for m, s in zip(rows.method[~keep], rows.seed[~keep], strict=True)]
        rows = rows.loc[keep]
        shown = [m for m in methods if (rows.method == m).any()]
        if not shown:
            continue
        md += [
            f"| {scenario_label(scen)}: method | seeds | preference response (lowest to highest seed) | "
            "seeds above 0 | signed-rank p |",
            "| --- | --- | --- | --- | --- |",
        ]
        for m in shown:
            mine = rows[rows.method == m]
            rho = np.array([preference_response(w, p) for w, p in zip(mine.preferences, mine.points, strict=True)])
            _, p = exact_signed_rank_p(rho)
            md.append(
                f"| {LABEL[m]} | {len(rho)} | {_fmt(rho.mean())} ({_fmt(rho.min())} to {_fmt(rho.max())}) | "
                f"{int((rho > 0).sum())} | {_fmt(p, 3)} |"
            )
        if left:
            md += ["", "Left out, their records holding no test preference per test return: " + ", ".join(left) + "."]
        md.append("")
    intro = (
        "Does the behaviour follow the preference?  Per run, Spearman's rank correlation between the test "
        "preferences' weight on an objective and the run's mean test return on it, averaged over the objectives "
        "(1: the more weight an objective gets, the more of it the run gathers; 0: returns that do not follow the "
        "preference); the signed-rank p against 0 is uncorrected, a description and no verdict.  Where the "
        "oracle's is near 0 too, one behaviour is best at every preference (the objectives do not conflict there); "
        "where it is high, a method near 0 does not follow the trade-off the front offers.  The test preferences "
        "come in one order (the weight on the first objective rises with the block), the learners go on learning "
        "through the test blocks, and in the non-stationary group the objects move between them, so a response "
        "can also come from the order: a gain on both objectives over the blocks mostly cancels in the average, "
        "and random skills, which learns nothing and moves, shows how much the moves give."
    )
    return [intro, "", *md] if md else []
