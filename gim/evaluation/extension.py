"""The project's extension beyond the paper (drift-aware GIM-MORL): its comparison with GIM-MORL and how well its
detector finds the layout moves.  Pure functions over tables and run folders; not the paper's claims.

- **Reward**: per scenario and group, the extension against GIM-MORL on the sum of median rewards and on the
  normalised hypervolume, paired by seed (two-sided Wilcoxon), Holm-adjusted over the extension's own family
  (every scenario x group cell of one metric), with the attainable p, Hodges-Lehmann and A12, and one verdict per
  cell by the report's rules ("better than GIM-MORL").
- **Detection** (``drift.json`` of each run): in the non-stationary group, per layout move (the first protocol
  episode of a new layout), the episodes until the first alarm before the next move (the delay), and the moves no
  alarm followed (missed); the agent's delay (alarms are handled when a block ends: to the first block that
  acted on the alarm); whether the alarms are tied to the moves at all, by a circular-shift permutation test
  of the alarm times against the move times (pooled over seeds); in the stationary group, where nothing
  moves, every alarm is false: alarms per 100 episodes.  Mean and standard deviation over seeds.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gim.evaluation.records import per_seed
from gim.evaluation.verdicts import significance_verdict
from gim.morl.drift import (
    SHIFT_WINDOW,
    agent_delays,
    circular_shift_p,
    detection_delays,
    false_alarms_per_100,
    pooled_shift_p,
)
from gim.stats import ALPHA, holm, paired_wilcoxon

OURS = "gim_morl"


def reward_comparison(df: pd.DataFrame, ext: str, cells: list[tuple[str, str]]) -> dict[str, list[dict]]:
    """Per metric: one row per (group, scenario) cell with both methods' runs; Holm over the cells of a metric."""
    out: dict[str, list[dict]] = {}
    for col in ("sum_median", "hv"):
        rows = []
        for group, scen in cells:
            a, b = per_seed(df, ext, scen, group, col), per_seed(df, OURS, scen, group, col)
            if a and b:
                rows.append({"group": group, "scenario": scen, "method": "GIM-MORL", **paired_wilcoxon(a, b)})
        for r, p in zip(rows, holm([r["p"] for r in rows]), strict=True):
            r["p_holm"] = p
        for r, p in zip(rows, holm([r["min_p"] for r in rows]), strict=True):
            r["attainable_p"], r["can_reach_005"] = p, p < ALPHA
        for r in rows:
            v = significance_verdict([r])
            r["verdict"], r["reason"] = v.verdict, v.reason
        out[col] = rows
    return out


#: the detector settings a reader needs to tell the extension's variants apart (``method.drift``)
SETTINGS = ("detector", "streams", "return_scale", "features")


def _setting(key: str, value) -> str:
    if key == "features":
        return f"features=[{', '.join(value)}]" if value else "features=all"
    return f"{key}={value}"


def detector_settings(runs: Path | None, ext: str) -> list[str]:
    """The distinct ``method.drift`` settings of the extension's runs (from each run's ``config.yaml``), one line
    each, e.g. ``detector=adwin, streams=returns, return_scale=preference, features=all``."""
    from omegaconf import OmegaConf

    seen: set[str] = set()
    for f in sorted(Path(runs).glob(f"morl/*/*/{ext}/seed*/config.yaml")) if runs is not None else []:
        drift = OmegaConf.to_container(OmegaConf.load(f)).get("method", {}).get("drift", {})
        seen.add(", ".join(_setting(k, drift[k]) for k in SETTINGS if k in drift))
    return sorted(seen)


def run_detection(run: Path) -> dict | None:
    """One run folder's alarms against its layout moves (None without ``drift.json``)."""
    path = run / "drift.json"
    if not path.is_file():
        return None
    drift = json.loads(path.read_text())
    episodes = pd.read_csv(run / "episodes.csv")
    alarms = sorted({int(a["episode"]) for a in drift["alarms"]})
    first = episodes.groupby("layout").episode.min().sort_values().tolist()
    moves = [int(e) for e in first[1:]]
    horizon = int(np.diff(first).min()) if len(first) > 1 else len(episodes)
    delays, missed = detection_delays(moves, alarms, horizon)
    has_blocks = {"phase", "block"} <= set(episodes.columns)
    starts = episodes.groupby(["phase", "block"]).episode.min().tolist() if has_blocks else []
    detected, shift_p, null = circular_shift_p(moves, alarms, min(SHIFT_WINDOW, horizon), len(episodes))
    rate = len(alarms) / max(len(episodes), 1)
    ends = [*moves[1:], len(episodes)] if moves else []
    windows = [b - a for a, b in zip(moves, ends, strict=True)]
    return {
        "alarms_per_100": 100.0 * rate,
        # a detector alarming at random at the same rate would miss a move with probability (1 - rate) ** window
        "chance_missed": float(np.mean([(1 - rate) ** w for w in windows])) if windows else float("nan"),
        "gap": int(min(np.diff(moves))) if len(moves) > 1 else (windows[0] if windows else 0),
        "alarms": alarms,
        "moves": moves,
        "delays": delays,
        "agent_delays": agent_delays(moves, alarms, horizon, starts),
        "detected": detected,
        "shift_p": shift_p,
        "shift_null": null,
        "missed": missed,
        "episodes": len(episodes),
        "false_per_100": false_alarms_per_100(alarms, len(episodes)) if not moves else float("nan"),
        "returns": drift["returns"],
    }


def detection_table(runs: Path | None, ext: str, scenarios: list[str]) -> list[dict]:
    """Per scenario and group: detection over the seeds whose runs kept ``drift.json``."""
    rows: list[dict] = []
    if runs is None:
        return rows
    for scen in scenarios:
        for group in ("stationary", "nonstationary"):
            found = {}
            for seed_dir in sorted((Path(runs) / "morl" / scen / group / ext).glob("seed*")):
                det = run_detection(seed_dir)
                if det is not None:
                    found[int(seed_dir.name[4:])] = det
            if not found:
                continue
            per_seed_delay = [np.mean(det["delays"]) for det in found.values() if det["delays"]]
            per_seed_agent = [np.mean(det["agent_delays"]) for det in found.values() if det["agent_delays"]]
            with_moves = [det for det in found.values() if det["moves"]]
            shown = max(sorted(found), key=lambda k: len(found[k]["alarms"]))  # the figure's seed: most alarms
            moves = sum(len(det["moves"]) for det in found.values())
            rows.append(
                {
                    "scenario": scen,
                    "group": group,
                    "seeds": sorted(found),
                    "moves": moves,
                    "missed": sum(det["missed"] for det in found.values()),
                    "delay_mean": float(np.mean(per_seed_delay)) if per_seed_delay else float("nan"),
                    "delay_std": float(np.std(per_seed_delay)) if per_seed_delay else float("nan"),
                    "agent_delay_mean": float(np.mean(per_seed_agent)) if per_seed_agent else float("nan"),
                    "agent_delay_std": float(np.std(per_seed_agent)) if per_seed_agent else float("nan"),
                    # circular-shift permutation test of alarm times against move times, pooled over the seeds
                    "shift_p": pooled_shift_p(
                        [det["shift_null"] for det in with_moves], [det["detected"] for det in with_moves]
                    )
                    if with_moves
                    else float("nan"),
                    "false_per_100_mean": float(np.mean([det["false_per_100"] for det in found.values()]))
                    if group == "stationary"
                    else float("nan"),
                    "false_per_100_std": float(np.std([det["false_per_100"] for det in found.values()]))
                    if group == "stationary"
                    else float("nan"),
                    "alarms_per_seed": float(np.mean([len(det["alarms"]) for det in found.values()])),
                    "alarms_per_100": float(np.mean([det["alarms_per_100"] for det in found.values()])),
                    "missed_share": sum(det["missed"] for det in found.values()) / moves if moves else float("nan"),
                    "chance_missed": float(np.nanmean([det["chance_missed"] for det in found.values()]))
                    if moves
                    else float("nan"),
                    "gap": min((det["gap"] for det in found.values() if det["moves"]), default=0),
                    "example": found[shown],
                    "example_seed": shown,
                }
            )
    return rows


def stream_figure(row: dict, label: str) -> bytes:
    """The served policy's scalarised return per episode (one seed), the true layout moves and the alarms."""
    from gim.evaluation.figures import _plt, _png

    plt = _plt()
    ex = row["example"]
    fig, ax = plt.subplots(figsize=(9, 3))
    ret = pd.DataFrame(ex["returns"])
    ax.plot(ret.episode, ret["return"], lw=0.8, color="#4c72b0", label="scalarised return")
    for k, m in enumerate(ex["moves"]):
        ax.axvline(m, color="#999", lw=0.6, ls="--", label="layout move" if k == 0 else None)
    if ex["alarms"]:
        y = np.interp(ex["alarms"], ret.episode, ret["return"])
        ax.scatter(ex["alarms"], y, color="#c44e52", zorder=3, s=18, label="alarm")
    ax.set_title(f"{label} ({row['group']}), seed {row['example_seed']}: returns, layout moves and alarms")
    ax.set_xlabel("protocol episode")
    ax.legend(loc="lower right", fontsize=7)
    return _png(fig)
