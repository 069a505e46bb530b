"""Per-seed result tables for docs/results.md from run folders: `python docs/data/make_tables.py RUNS OUT.csv`.

One row per (method, scenario, group, seed): the sum of median rewards, the training and test episodes and
control steps, and GIM-MORL's mean |pre-tanh|; read from each run's summary.json."""

import csv
import json
import sys
from pathlib import Path


def main(runs: str, out: str) -> None:
    rows = []
    for f in sorted(Path(runs).glob("morl/*/*/*/seed*/summary.json")):
        s = json.loads(f.read_text())
        e, c = s.get("env_episodes_used", {}), s.get("control_steps_used", {})
        rows.append(
            {
                "method": s["method"],
                "scenario": s["scenario"],
                "group": s["group"],
                "seed": s["seed"],
                "sum_of_median_rewards": round(float(s["sum_of_median_rewards"]), 3),
                "train_episodes": e.get("train", ""),
                "test_episodes": e.get("test", ""),
                "train_control_steps": c.get("train", ""),
                "test_control_steps": c.get("test", ""),
                "pre_tanh_abs_mean": s.get("method_metrics", {}).get("hddpg_pre_tanh_abs_mean", ""),
                "rules_version": s.get("rules", {}).get("rules_version", 1),
            }
        )
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {len(rows)} rows to {out}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
