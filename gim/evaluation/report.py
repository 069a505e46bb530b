"""`gim report`: read the records, compute the paper's metrics and statistics, write HTML and Markdown.

Records are the run folders under ``runs/`` (``skills/<sampler>/seed<k>/metrics.json``,
``morl/<scenario>/<group>/<method>/seed<k>/summary.json``) or, with
``--experiment``, the same files downloaded from MLflow.  The report holds the
paper's figures and tables, the budget, seeds, code version and machine, and a
"Paper vs this run" section.  Missing methods or runs are named, never skipped.
"""

from __future__ import annotations

import base64
import io
import json
import platform
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from gim import __version__
from gim.errors import UserError
from gim.evaluation.metrics import normalised_hypervolumes
from gim.evaluation.rules import rule_differences
from gim.evaluation.stats import comparison_table, paired_wilcoxon
from gim.morl.methods import label as _label
from gim.morl.methods import methods as registered
from gim.skills.rewards import SKILL_NAMES

OURS = "gim_morl"
SCENARIOS = ("sar", "ts", "rg")
GROUPS = ("stationary", "nonstationary")
GROUP_LABEL = {"stationary": "stationary", "nonstationary": "non-stationary"}  # the paper's spelling
PAPER_NONSTATIONARY_GAIN = {"sar": 57.0, "ts": 30.0, "rg": 65.0}
PAPER_HV_GAIN = 50.0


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


@dataclass
class Records:
    skills: pd.DataFrame  # sampler, seed, skill, success, exploration
    morl: list[dict]  # summary.json contents
    problems: list[str] = field(default_factory=list)


def _read_json(path: Path, problems: list[str]) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"unreadable record {path}: {exc}") from exc


def load_records(runs: Path) -> Records:
    """Every finished run under ``runs`` (UserError when there is none)."""
    if not runs.is_dir():
        raise UserError(f"no records at {runs}: not a folder; run 'gim skills train' / 'gim morl run' first")
    problems: list[str] = []
    rows = []
    for f in sorted(runs.glob("skills/*/seed*/metrics.json")):
        data = _read_json(f, problems)
        sampler, seed = f.parent.parent.name, int(f.parent.name[4:])
        for skill in SKILL_NAMES:
            try:
                rows.append(
                    {
                        "sampler": sampler,
                        "seed": seed,
                        "skill": skill,
                        "success": float(data["success"][skill]),
                        "exploration": float(data["exploration"][skill]),
                    }
                )
            except (KeyError, TypeError, ValueError) as exc:
                raise UserError(f"unreadable record {f}: missing {exc}") from exc
    morl = []
    for f in sorted(runs.glob("morl/*/*/*/seed*/summary.json")):
        data = _read_json(f, problems)
        needed = ("method", "scenario", "group", "seed", "median_scalarised", "mean_vector_returns")
        if not isinstance(data, dict) or any(k not in data for k in needed):
            raise UserError(f"unreadable record {f}: it lacks one of {', '.join(needed)}")
        morl.append(data)
    if not rows and not morl:
        raise UserError(f"no records under {runs}: run 'gim skills train' and 'gim morl run' (or make reproduce) first")
    return Records(pd.DataFrame(rows, columns=["sampler", "seed", "skill", "success", "exploration"]), morl, problems)


def records_from_mlflow(experiment: str, runs_dir: str, dest: Path) -> Path:
    """Download the records of an MLflow experiment into ``dest`` in the run-folder layout."""
    import mlflow

    from gim.tracking import tracking_uri

    mlflow.set_tracking_uri(tracking_uri(runs_dir))
    exp = mlflow.get_experiment_by_name(experiment)
    if exp is None:
        raise UserError(f"no MLflow experiment '{experiment}' at {mlflow.get_tracking_uri()}")
    client = mlflow.tracking.MlflowClient()
    for run in client.search_runs([exp.experiment_id]):
        p = run.data.params
        phase = run.data.tags.get("phase")
        try:
            if phase == "skills":
                out = dest / "skills" / p["sampler.name"] / f"seed{p['seed']}"
                out.mkdir(parents=True, exist_ok=True)
                client.download_artifacts(run.info.run_id, "metrics.json", str(out))
            elif phase == "morl":
                group = "stationary" if p["stationary"] == "True" else "nonstationary"
                out = dest / "morl" / p["scenario.name"] / group / p["method.name"] / f"seed{p['seed']}"
                out.mkdir(parents=True, exist_ok=True)
                client.download_artifacts(run.info.run_id, "summary.json", str(out))
        except Exception:  # an unfinished run has no artifacts yet: it is reported as missing
            continue
    return dest


# -- tables ---------------------------------------------------------------------
def morl_frame(records: Records) -> pd.DataFrame:
    rows = []
    for r in records.morl:
        rows.append(
            {
                "method": r["method"],
                "scenario": r["scenario"],
                "group": r["group"],
                "seed": int(r["seed"]),
                "budget": r.get("budget", "?"),
                "sum_median": float(np.sum(r["median_scalarised"])),
                "medians": r["median_scalarised"],
                "points": np.asarray(r["mean_vector_returns"], dtype=float),
                "rules": r.get("rules", {}),
            }
        )
    return pd.DataFrame(rows)


def add_hypervolume(df: pd.DataFrame, references: dict[str, list[float]]) -> pd.DataFrame:
    """Normalised hypervolume per run, against the union of all methods' points per scenario and group."""
    df = df.copy()
    df["hv"] = np.nan
    for (scen, _group), part in df.groupby(["scenario", "group"]):
        ref = np.asarray(references[scen], dtype=float)
        hv = normalised_hypervolumes({i: row.points for i, row in part.iterrows()}, ref)
        for i, v in hv.items():
            df.loc[i, "hv"] = v
    return df


def _per_seed(df: pd.DataFrame, method: str, scen: str, group: str, col: str) -> dict[int, float]:
    part = df[(df.method == method) & (df.scenario == scen) & (df.group == group)]
    return {int(s): float(v) for s, v in zip(part.seed, part[col], strict=True)}


# -- figures ---------------------------------------------------------------------
def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return buf.getvalue()


def skill_boxplots(skills: pd.DataFrame, column: str, title: str) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 4))
    samplers = [s for s in ("gime", "random") if s in set(skills.sampler)]
    width = 0.8 / max(1, len(samplers))
    for k, sampler in enumerate(samplers):
        data = [skills[(skills.sampler == sampler) & (skills.skill == s)][column].values for s in SKILL_NAMES]
        pos = np.arange(len(SKILL_NAMES)) + (k - (len(samplers) - 1) / 2) * width
        bp = ax.boxplot(data, positions=pos, widths=width * 0.9, patch_artist=True)
        for b in bp["boxes"]:
            b.set_facecolor(("#4c72b0", "#dd8452")[k])
        ax.plot([], [], color=("#4c72b0", "#dd8452")[k], lw=8, label="GIME" if sampler == "gime" else "random")
    ax.set_xticks(np.arange(len(SKILL_NAMES)), [s.replace("_", " ") for s in SKILL_NAMES], rotation=30, ha="right")
    ax.set_title(title)
    ax.legend()
    return _png(fig)


def median_reward_figure(df: pd.DataFrame, group: str, methods: list[str], prefs: list) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(SCENARIOS), 1, figsize=(9, 3.2 * len(SCENARIOS)), squeeze=False)
    for ax, scen in zip(axes[:, 0], SCENARIOS, strict=True):
        for k, m in enumerate(methods):
            part = df[(df.method == m) & (df.scenario == scen) & (df.group == group)]
            if part.empty:
                continue
            med = np.array(part.medians.tolist())
            x = np.arange(med.shape[1]) + (k - (len(methods) - 1) / 2) * 0.18
            ax.errorbar(x, med.mean(axis=0), yerr=med.std(axis=0), fmt="o", capsize=3, label=LABEL[m])
        ax.set_xticks(np.arange(len(prefs)), [f"P{i + 1}" for i in range(len(prefs))])
        ax.set_title(f"{scen.upper()} ({group}): mean median reward per preference, std bars")
        ax.legend(fontsize=8)
    return _png(fig)


def hypervolume_figure(df: pd.DataFrame, group: str, methods: list[str]) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4))
    width = 0.8 / len(methods)
    for k, m in enumerate(methods):
        data = [df[(df.method == m) & (df.scenario == s) & (df.group == group)].hv.dropna().values for s in SCENARIOS]
        pos = np.arange(len(SCENARIOS)) + (k - (len(methods) - 1) / 2) * width
        ax.boxplot([d if len(d) else [np.nan] for d in data], positions=pos, widths=width * 0.9)
        for p in pos:
            ax.annotate(LABEL[m], (p, 1.02), rotation=90, fontsize=6, ha="center", annotation_clip=False)
    ax.set_xticks(np.arange(len(SCENARIOS)), [s.upper() for s in SCENARIOS])
    ax.set_ylabel("normalised hypervolume")
    ax.set_title(f"Normalised hypervolume ({group})")
    return _png(fig)


# -- the report ------------------------------------------------------------------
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


def _fmt(x: float, d: int = 2) -> str:
    return "n/a" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.{d}f}"


def build_report(
    records: Records, compare: list[str], references: dict[str, list[float]], expected_seeds: list[int] | None = None
) -> tuple[str, dict[str, bytes], dict]:
    """Markdown text, figures (name -> PNG) and the claims table."""
    methods = [OURS] + [m for m in compare if m != OURS]
    md: list[str] = []
    figs: dict[str, bytes] = {}
    claims: list[dict] = []
    df = morl_frame(records)
    budgets = sorted(set(df.budget)) if not df.empty else []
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
    rules = [r for r in df.rules] if not df.empty else []
    for line in rule_differences(rules):
        md.append(f"- differs from the paper: {line}")
    md.append("")
    missing: list[str] = []

    # phase 1
    sk = records.skills
    md += ["## Phase 1: generic skills (GIME vs random)", ""]
    if sk.empty:
        missing.append("phase 1: no skill-learning runs")
        md += ["No skill-learning runs were found.", ""]
    else:
        for s in ("gime", "random"):
            if s not in set(sk.sampler):
                missing.append(f"phase 1: no runs of the {s} sampler")
        figs["skills_success"] = skill_boxplots(sk, "success", "Skill success ratio (last cycles), over runs")
        figs["skills_exploration"] = skill_boxplots(sk, "exploration", "Skill exploration ratio, over runs")
        md += [
            "![skill success](figures/skills_success.png)",
            "",
            "![skill exploration](figures/skills_exploration.png)",
            "",
            "| skill | GIME success | random success | p (Wilcoxon, paired by seed) | GIME explored "
            "| random explored |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        diffs = {}
        for skill in SKILL_NAMES:
            g = sk[(sk.sampler == "gime") & (sk.skill == skill)]
            r = sk[(sk.sampler == "random") & (sk.skill == skill)]
            test = paired_wilcoxon(dict(zip(g.seed, g.success, strict=True)), dict(zip(r.seed, r.success, strict=True)))
            diffs[skill] = (g.success.mean() if len(g) else np.nan) - (r.success.mean() if len(r) else np.nan)
            md.append(
                f"| {skill} | {_fmt(g.success.mean())} ± {_fmt(g.success.std())} | {_fmt(r.success.mean())} ± "
                f"{_fmt(r.success.std())} | {_fmt(test['p'], 3)} (n={test['n_pairs']}) | "
                f"{_fmt(g.exploration.mean())} | {_fmt(r.exploration.mean())} |"
            )
        md.append("")
        valid = {k: v for k, v in diffs.items() if not np.isnan(v)}
        if valid:
            better = sum(v > 0 for v in valid.values())
            claims.append(
                {
                    "claim": "GIME outperforms random sampling on every skill",
                    "measured": f"GIME higher on {better} of {len(valid)} skills",
                    "verdict": better == len(valid),
                }
            )
            top2 = sorted(valid, key=valid.get, reverse=True)[:2]
            claims.append(
                {
                    "claim": "the margin is largest on bounce back and turn around",
                    "measured": f"largest margins: {', '.join(top2)}",
                    "verdict": set(top2) == {"bounce_back", "turn_around"},
                }
            )

    # phase 2
    md += ["## Phase 2: policy coverage sets", ""]
    if df.empty:
        missing.append("phase 2: no runs of any method")
    else:
        df = add_hypervolume(df, references)
        want = expected_seeds if expected_seeds is not None else seeds
        for group in GROUPS:
            for scen in SCENARIOS:
                for m in methods:
                    got = set(_per_seed(df, m, scen, group, "sum_median"))
                    lack = [s for s in want if s not in got]
                    if lack:
                        missing.append(f"{LABEL[m]} on {scen.upper()} ({group}): missing seeds {lack}")
        prefs = records.morl[0]["test_preferences"]
        stats = {}
        for group in GROUPS:
            figs[f"median_{group}"] = median_reward_figure(df, group, methods, prefs)
            figs[f"hv_{group}"] = hypervolume_figure(df, group, methods)
            md += [
                f"### {group.capitalize()} scenarios",
                "",
                f"![median reward](figures/median_{group}.png)",
                "",
                f"![hypervolume](figures/hv_{group}.png)",
                "",
                "| scenario | method | sum of median rewards | normalised HV | p vs GIM-MORL (Holm), SMR | "
                "GIM-MORL improvement, SMR | p vs GIM-MORL (Holm), HV | GIM-MORL improvement, HV |",
                "| --- | --- | --- | --- | --- | --- | --- | --- |",
            ]
            for scen in SCENARIOS:
                ours_s = _per_seed(df, OURS, scen, group, "sum_median")
                ours_h = _per_seed(df, OURS, scen, group, "hv")
                # the Holm family of the paper's claims holds the paper's methods only; the floors have their own
                others = [
                    m
                    for m in methods
                    if m != OURS and m in paper_methods() and _per_seed(df, m, scen, group, "sum_median")
                ]
                t_s = {
                    r["method"]: r
                    for r in comparison_table(ours_s, {m: _per_seed(df, m, scen, group, "sum_median") for m in others})
                }
                t_h = {
                    r["method"]: r
                    for r in comparison_table(ours_h, {m: _per_seed(df, m, scen, group, "hv") for m in others})
                }
                stats[(group, scen)] = (t_s, t_h)
                for m in methods:
                    part = df[(df.method == m) & (df.scenario == scen) & (df.group == group)]
                    if part.empty:
                        md.append(f"| {scen.upper()} | {LABEL[m]} | missing | missing | | | | |")
                        continue
                    cells = ["", "", "", ""]
                    if m != OURS and m in t_s:
                        a, b = t_s[m], t_h[m]
                        warn = "" if a["can_reach_005"] else " (too few pairs for p < 0.05)"
                        cells = [
                            f"{_fmt(a['p_holm'], 3)}{warn}",
                            f"{_fmt(a['improvement_pct'], 1)} %",
                            f"{_fmt(b['p_holm'], 3)}",
                            f"{_fmt(b['improvement_pct'], 1)} %",
                        ]
                    md.append(
                        f"| {scen.upper()} | {LABEL[m]} | {_fmt(part.sum_median.mean())} ± "
                        f"{_fmt(part.sum_median.std())} | {_fmt(part.hv.mean(), 3)} ± {_fmt(part.hv.std(), 3)} | "
                        + " | ".join(cells)
                        + " |"
                    )
            md.append("")
        claims += _phase2_claims(df, stats, methods)
        floor_md, floor_claims = _floor_section(df)
        md += floor_md
        claims += floor_claims
    md += ["## Missing methods and runs", ""]
    md += [f"- {m}" for m in missing] if missing else ["None: every expected method and seed is present."]
    md += ["", "## Paper vs this run", "", "| the paper's claim | this run | verdict |", "| --- | --- | --- |"]
    for c in claims:
        verdict = "reproduced" if c["verdict"] else "not reproduced"
        md.append(f"| {c['claim']} | {c['measured']} | {verdict} |")
    if not claims:
        md.append("| (no claim could be checked: no runs) | | |")
    md.append("")
    return "\n".join(md), figs, {"claims": claims, "missing": missing}


def _mean(df, m, scen, group, col):
    part = df[(df.method == m) & (df.scenario == scen) & (df.group == group)][col]
    return float(part.mean()) if len(part) else np.nan


def _floor_section(df) -> tuple[list[str], list[dict]]:
    """Every method against the floors present, same seeds: the project's check that a method learned at all.

    Per scenario, group and method, its Holm family is its comparisons with the floors (two tests).
    """
    floors = [f for f in registered("floor") if f in set(df.method)]
    if not floors:
        return [], []
    md = [
        "## Floors: did each method learn?",
        "",
        "A method learned in a scenario and group if it beats every floor on the same seeds (the project's "
        "check, not the paper's; Holm over the floors, per method).",
        "",
        "| group | scenario | method | sum of median rewards | "
        + " | ".join(f"{LABEL[f]}: mean, seeds ahead, Holm p" for f in floors)
        + " | beats every floor |",
        "| --- | --- | --- | --- | " + " | ".join("---" for _ in floors) + " | --- |",
    ]
    claims = []
    for group in GROUPS:
        for scen in SCENARIOS:
            for m in paper_methods():
                ours = _per_seed(df, m, scen, group, "sum_median")
                if not ours:
                    continue
                rows = comparison_table(ours, {f: _per_seed(df, f, scen, group, "sum_median") for f in floors})
                cells, beats = [], True
                for f, row in zip(floors, rows, strict=True):
                    theirs = _per_seed(df, f, scen, group, "sum_median")
                    pairs = sorted(set(ours) & set(theirs))
                    ahead = sum(ours[k] > theirs[k] for k in pairs)
                    cells.append(f"{_fmt(row['mean_theirs'])}, {ahead} of {len(pairs)}, {_fmt(row['p_holm'], 3)}")
                    beats = beats and bool(pairs) and ahead == len(pairs)
                md.append(
                    f"| {GROUP_LABEL[group]} | {scen.upper()} | {LABEL[m]} | {_fmt(np.mean(list(ours.values())))} | "
                    + " | ".join(cells)
                    + f" | {'yes' if beats else 'no'} |"
                )
                if m == OURS:
                    claims.append(
                        {
                            "claim": f"(project check, not the paper's) {GROUP_LABEL[group]} {scen.upper()}: "
                            "GIM-MORL above every floor on every seed",
                            "measured": "; ".join(f"{LABEL[f]} {c}" for f, c in zip(floors, cells, strict=True)),
                            "verdict": beats,
                        }
                    )
    md.append("")
    return md, claims


def _phase2_claims(df, stats, methods) -> list[dict]:
    claims = []
    methods = [m for m in methods if m in paper_methods()]
    stats = {k: tuple({m: r for m, r in t.items() if m in paper_methods()} for t in v) for k, v in stats.items()}
    has = set(df.method) & set(paper_methods())
    if {"ols", "tlo"} <= has:
        tops, ok = [], True
        for scen in SCENARIOS:
            means = {m: _mean(df, m, scen, "stationary", "sum_median") for m in methods}
            if any(np.isnan(v) for v in means.values()):
                tops.append(f"{scen.upper()}: runs missing")
                ok = False
                continue
            ranking = sorted(methods, key=lambda m: -means[m])
            tops.append(f"{scen.upper()}: {', '.join(LABEL[m] for m in ranking[:2])}")
            ok = ok and set(ranking[:2]) == {"ols", "tlo"}
        claims.append(
            {
                "claim": "stationary: OLS and TLO achieve the highest sum of median rewards",
                "measured": "; ".join(tops),
                "verdict": ok,
            }
        )
    if {OURS, "im_morl"} <= has:
        wins = [
            s.upper()
            for s in SCENARIOS
            if _mean(df, OURS, s, "stationary", "sum_median") > _mean(df, "im_morl", s, "stationary", "sum_median")
        ]
        claims.append(
            {
                "claim": "stationary: GIM-MORL above IM-MORL",
                "measured": f"GIM-MORL higher on {', '.join(wins) or 'no scenario'}",
                "verdict": len(wins) == 3,
            }
        )
    hv_gains = []
    for scen in SCENARIOS:
        if ("nonstationary", scen) not in stats:
            continue
        t_s, t_h = stats[("nonstationary", scen)]
        if not t_s:
            continue
        gain = float(np.nanmean([r["improvement_pct"] for r in t_s.values()]))
        sig = all(r["p_holm"] < 0.05 and r["mean_ours"] > r["mean_theirs"] for r in t_s.values())
        claims.append(
            {
                "claim": f"non-stationary {scen.upper()}: GIM-MORL significantly best on median reward, "
                f"by {PAPER_NONSTATIONARY_GAIN[scen]:.0f} % on average",
                "measured": f"{gain:.1f} % on average; significant (Holm p < 0.05) against all: {sig}",
                "verdict": sig and gain > 0,
            }
        )
        hv_pct = [r["improvement_pct"] for r in t_h.values() if np.isfinite(r["improvement_pct"])]
        hv_gains.append(
            (
                float(np.mean(hv_pct)) if hv_pct else np.nan,  # n/a where every hypervolume is 0
                all(r["p_holm"] < 0.05 and r["mean_ours"] > r["mean_theirs"] for r in t_h.values()),
            )
        )
    if hv_gains:
        defined = [x for x, _ in hv_gains if np.isfinite(x)]  # n/a where every method's hypervolume is 0
        g = float(np.mean(defined)) if defined else np.nan
        sig = all(s for _, s in hv_gains)
        claims.append(
            {
                "claim": f"non-stationary: GIM-MORL significantly best on hypervolume, by {PAPER_HV_GAIN:.0f} % "
                "on average over the scenarios",
                "measured": f"{_fmt(g, 1)} % on average over {len(defined)} of {len(hv_gains)} scenarios "
                f"(the rest: every hypervolume 0); significant in every scenario: {sig}",
                "verdict": sig and g > 0,
            }
        )
    return claims


def write_report(md: str, figs: dict[str, bytes], out: Path) -> tuple[Path, Path]:
    """``report.md`` (figures beside it) and a self-contained ``report.html``."""
    import html

    out.mkdir(parents=True, exist_ok=True)
    (out / "figures").mkdir(exist_ok=True)
    for name, png in figs.items():
        (out / "figures" / f"{name}.png").write_bytes(png)
    (out / "report.md").write_text(md)
    body = []
    in_table = False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= {"-", " "}:
                continue
            if not in_table:
                body.append("<table>")
                in_table = True
                body.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
            else:
                body.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            body.append("</table>")
            in_table = False
        if line.startswith("!["):
            name = line[line.index("(") + 1 : line.index(")")].split("/")[-1][:-4]
            b64 = base64.b64encode(figs[name]).decode()
            body.append(f'<p><img alt="{name}" src="data:image/png;base64,{b64}"></p>')
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{html.escape(line.lstrip('# '))}</h{level}>")
        elif line.startswith("- "):
            body.append(f"<li>{html.escape(line[2:])}</li>")
        elif line.strip():
            body.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        body.append("</table>")
    style = (
        "body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px}img{max-width:100%}"
    )
    (out / "report.html").write_text(
        f"<!doctype html><html><head><meta charset='utf-8'><title>GIM-MORL report</title>"
        f"<style>{style}</style></head><body>{''.join(body)}</body></html>"
    )
    return out / "report.html", out / "report.md"
