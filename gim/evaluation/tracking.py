"""The report's MLflow run: its inputs, statistics, floor tests, verdicts by claim id, tables and links to the runs
it summarised (beside :mod:`gim.tracking`, which records the runs themselves)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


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
