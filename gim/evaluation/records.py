"""Loading the records a report is made of: run folders under ``runs/``, or the same files from MLflow.

- phase 1: ``skills/<sampler>/seed<k>/metrics.json`` (success and exploration
  per skill) and ``cycles.csv`` (every cycle's success per skill: the
  learning curves);
- phase 2: ``morl/<scenario>/<group>/<method>/seed<k>/summary.json`` and
  ``episodes.csv`` (its training rows: the learning curves).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from gim.errors import UserError
from gim.metrics import hypervolume, nondominated, normalised_hypervolumes, normalising_hypervolume
from gim.skills.rewards import SKILL_NAMES


@dataclass
class Records:
    skills: pd.DataFrame  # sampler, seed, skill, success, exploration
    morl: list[dict]  # summary.json contents
    skill_curves: pd.DataFrame = field(default_factory=pd.DataFrame)  # sampler, seed, cycle, skill, success
    train_curves: pd.DataFrame = field(default_factory=pd.DataFrame)  # method, scenario, group, seed, episode, ret
    problems: list[str] = field(default_factory=list)
    refused: list[tuple[str, str]] = field(default_factory=list)  # (record path, why it was not used)


def check_summary(data: object) -> dict:
    """A phase-2 ``summary.json`` as the report reads it, or UserError naming what is wrong: the keys it needs,
    a whole-number seed, one finite median per test preference, one finite vector return per preference, as wide
    as the scenario's objectives."""
    needed = ("method", "scenario", "group", "seed", "median_scalarised", "mean_vector_returns")
    if not isinstance(data, dict) or any(k not in data for k in needed):
        raise UserError(f"it lacks one of {', '.join(needed)}")
    for k in ("method", "scenario", "group"):
        if not isinstance(data[k], str) or not data[k]:
            raise UserError(f"its {k} is not a name ({data[k]!r})")
    seed = data["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"its seed is not a whole number of at least 0 ({seed!r})")
    medians, means = data["median_scalarised"], data["mean_vector_returns"]
    prefs = data.get("test_preferences")
    n = len(prefs) if isinstance(prefs, list) else None
    try:
        m = np.asarray(medians, dtype=float)
        v = np.asarray(means, dtype=float)
    except (TypeError, ValueError) as exc:
        raise UserError(f"its medians or vector returns are not numbers ({exc})") from exc
    if m.ndim != 1 or not len(m) or (n is not None and len(m) != n):
        raise UserError(f"it has {m.size} medians for {n if n is not None else 'its'} test preferences")
    if v.ndim != 2 or len(v) != len(m):
        raise UserError(f"it has {len(v) if v.ndim else 0} vector returns for {len(m)} medians")
    if not (np.isfinite(m).all() and np.isfinite(v).all()):
        raise UserError("its medians or vector returns are not all finite (NaN or infinite)")
    k = len(scenario_objectives(data["scenario"]) or ())  # 0: unknown here, or without objectives: unchecked
    if k and v.shape[1] != k:
        raise UserError(f"its vector returns have {v.shape[1]} objectives; scenario {data['scenario']} has {k}")
    return data


def scenario_objectives(scenario: str) -> tuple[str, ...] | None:
    """A registered scenario's objective names in the order of its reward vector (None for one not registered
    here or whose class does not load: a registry fault is the registry's to report, not each record's)."""
    from gim.envs.scenarios import registry, scenario_class

    if scenario not in registry():
        return None
    try:
        return tuple(scenario_class(scenario).objectives)
    except UserError:
        return None


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"unreadable record {path}: {exc}") from exc


def _read_csv(path: Path, needed: tuple[str, ...]) -> pd.DataFrame | None:
    """A run's table, or None when the run kept none (records from MLflow); UserError when it is unreadable."""
    if not path.is_file():
        return None
    try:
        df = pd.read_csv(path)
    except (OSError, ValueError, pd.errors.EmptyDataError) as exc:
        raise UserError(f"unreadable record {path}: {exc}") from exc
    lacking = [c for c in needed if c not in df.columns]
    if lacking:
        raise UserError(f"unreadable record {path}: it lacks the column(s) {', '.join(lacking)}")
    return df


def load_records(runs: Path) -> Records:
    """Every finished run under ``runs`` (UserError when there is none)."""
    if not runs.is_dir():
        raise UserError(f"no records at {runs}: not a folder; run 'gim skills train' / 'gim morl run' first")
    rows, curves = [], []
    for f in sorted(runs.glob("skills/*/seed*/metrics.json")):
        data = _read_json(f)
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
        cyc = _read_csv(f.parent / "cycles.csv", ("cycle",))
        if cyc is not None:
            for skill in SKILL_NAMES:
                if f"success/{skill}" in cyc:
                    curves.append(
                        pd.DataFrame(
                            {
                                "sampler": sampler,
                                "seed": seed,
                                "cycle": cyc.cycle.values,
                                "skill": skill,
                                "success": cyc[f"success/{skill}"].values,
                            }
                        )
                    )
    morl, train, refused = [], [], []
    for f in sorted(runs.glob("morl/*/*/*/seed*/summary.json")):
        try:
            data, curve = _morl_record(f)
        except UserError as exc:
            refused.append((str(f.parent), str(exc)))
            continue
        morl.append(data)
        if curve is not None:
            train.append(curve)
    if not rows and not morl:
        if refused:
            raise UserError(
                f"no usable records under {runs}: {len(refused)} refused (first: {refused[0][0]}: {refused[0][1]})"
            )
        raise UserError(f"no records under {runs}: run 'gim skills train' and 'gim morl run' (or make reproduce) first")
    return Records(
        pd.DataFrame(rows, columns=["sampler", "seed", "skill", "success", "exploration"]),
        morl,
        pd.concat(curves, ignore_index=True) if curves else pd.DataFrame(),
        pd.concat(train, ignore_index=True) if train else pd.DataFrame(),
        refused=refused,
    )


def _morl_record(f: Path) -> tuple[dict, pd.DataFrame | None]:
    """One phase-2 run's summary (checked) and its training curve; UserError with the reason it is refused."""
    try:
        data = check_summary(_read_json(f))
    except UserError as exc:
        raise UserError(str(exc).removeprefix(f"unreadable record {f}: ")) from exc
    try:
        ep = _read_csv(f.parent / "episodes.csv", ("phase", "scalarised"))
    except UserError as exc:
        raise UserError(
            str(exc).replace(f"unreadable record {f.parent / 'episodes.csv'}: ", "its episodes.csv: ")
        ) from exc
    if ep is None:
        return data, None
    t = ep[ep.phase == "train"].reset_index(drop=True)
    if not len(t):
        return data, None
    # one scalarisation for every method (each trains at preferences of its own choosing): the mean of the run's
    # test preferences, so that the curves can be compared
    w = np.mean(np.asarray(data.get("test_preferences") or [[0.5, 0.5]], dtype=float), axis=0)
    cols = [f"return{i + 1}" for i in range(len(w))]
    try:
        ret = t[cols].to_numpy(dtype=float) @ w if all(c in t for c in cols) else t.scalarised.to_numpy(dtype=float)
    except (TypeError, ValueError) as exc:
        raise UserError(f"its episodes.csv has a return that is not a number ({exc})") from exc
    curve = pd.DataFrame(
        {
            "method": data["method"],
            "scenario": data["scenario"],
            "group": data["group"],
            "seed": int(data["seed"]),
            "episode": np.arange(len(t)),
            "ret": ret,
        }
    )
    return data, curve


def records_from_mlflow(experiment: str, runs_dir: str, dest: Path) -> Path:
    """Download the records of an MLflow experiment into ``dest`` in the run-folder layout."""
    import mlflow

    from gim.tracking import _quiet, tracking_uri

    _quiet()
    uri = tracking_uri(runs_dir)
    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///") :]).is_file():
        raise UserError(f"no MLflow experiment '{experiment}': there is no store at {uri}")
    mlflow.set_tracking_uri(uri)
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
                client.download_artifacts(run.info.run_id, "cycles.csv", str(out))
            elif phase == "morl":
                group = "stationary" if p["stationary"] == "True" else "nonstationary"
                out = dest / "morl" / p["scenario.name"] / group / p["method.name"] / f"seed{p['seed']}"
                out.mkdir(parents=True, exist_ok=True)
                client.download_artifacts(run.info.run_id, "summary.json", str(out))
                client.download_artifacts(run.info.run_id, "episodes.csv", str(out))
        except Exception:  # an unfinished run has no artifacts yet: it is reported as missing
            continue
    return dest


def budget_label(summary: dict) -> str:
    """A run's budget as the report compares it: its name and, where recorded, its protocol counts (records
    from before the counts were recorded show the name only, so they do not mix with newer ones)."""
    name = str(summary.get("budget", "?"))
    p = summary.get("protocol")
    if not isinstance(p, dict):
        return name
    return (
        f"{name} ({p.get('train_episodes')} training episodes in blocks of {p.get('episodes_per_preference')}, "
        f"{p.get('test_episodes')} test episodes per preference)"
    )


def morl_frame(records: Records) -> pd.DataFrame:
    """One row per phase-2 run: its method, scenario, group, seed, sum of median rewards and test points."""
    rows = []
    for r in records.morl:
        rows.append(
            {
                "method": r["method"],
                "scenario": r["scenario"],
                "group": r["group"],
                "seed": int(r["seed"]),
                "budget": budget_label(r),
                "sum_median": float(np.sum(r["median_scalarised"])),
                "medians": r["median_scalarised"],
                "points": np.asarray(r["mean_vector_returns"], dtype=float),
                "preferences": np.asarray(r.get("test_preferences") or [], dtype=float),
                "rules": r.get("rules", {}),
            }
        )
    cols = [
        *("method", "scenario", "group", "seed", "budget"),
        *("sum_median", "medians", "points", "preferences", "rules"),
    ]
    return pd.DataFrame(rows, columns=cols)


def add_hypervolume(df: pd.DataFrame, references: dict[str, list[float]]) -> pd.DataFrame:
    """Normalised hypervolume per run, against the union of the paper's methods' and the floors' points per
    scenario and group (an extension's, a reference method's and the ceiling's runs are measured on that same
    scale and never change it)."""
    from gim.morl.methods import registry

    df = df.copy()
    df["hv"] = np.nan
    specs = registry()
    for (scen, _group), part in df.groupby(["scenario", "group"]):
        ref = np.asarray(references[scen], dtype=float)
        base = {
            i: row.points
            for i, row in part.iterrows()
            if getattr(specs.get(row.method), "role", "") not in ("extension", "reference", "ceiling")
        }
        hv = normalised_hypervolumes(base or {i: row.points for i, row in part.iterrows()}, ref)
        for i, v in hv.items():
            df.loc[i, "hv"] = v
        scale = normalising_hypervolume(base, ref) if base else 0.0
        for i, row in part.iterrows():
            if i not in hv:
                df.loc[i, "hv"] = (
                    hypervolume(nondominated(np.atleast_2d(row.points)), ref) / scale if scale > 0 else 0.0
                )
    return df


def per_seed(df: pd.DataFrame, method: str, scen: str, group: str, col: str) -> dict[int, float]:
    """``{seed: value}`` of one method's runs in one scenario and group."""
    part = df[(df.method == method) & (df.scenario == scen) & (df.group == group)]
    return {int(s): float(v) for s, v in zip(part.seed, part[col], strict=True)}


def has_runs(df: pd.DataFrame, scen: str, group: str) -> bool:
    """Whether any method has runs in one scenario and group (a scenario without any is named missing once)."""
    return not df[(df.scenario == scen) & (df.group == group)].empty


def report_scenarios(df=None) -> list[str]:
    """The scenarios a report covers: the paper's three always (a missing one is named missing), any other
    registered phase-2 scenario when it has runs; in the registry's order."""
    from gim.envs.scenarios import scenarios

    present = set() if df is None or len(df) == 0 else set(df.scenario)
    return [s for s in scenarios() if s in ("sar", "ts", "rg") or s in present]


def scenario_label(name: str) -> str:
    """A scenario's short name in tables and figures (the registry's label; the name, upper case, otherwise)."""
    from gim.envs.scenarios import registry, scenario_class

    return scenario_class(name).label if name in registry() else name.upper()
