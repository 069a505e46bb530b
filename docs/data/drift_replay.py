"""Replay the recorded start-view stream (start_depth per protocol episode, from each run's checkpoint history)
through the project's DriftMonitor with other detector settings; the start view does not depend on the policy,
so the alarms are those a live run would raise up to its first alarm.

    python docs/data/drift_replay.py runs/drift-8b2b7fb/startview method.drift.detector=adwin \
        method.drift.detector=page_hinkley,method.drift.ph_threshold=0.5 ...

Each argument after the runs folder is one setting (comma-separated overrides); per group it prints the alarms
per 100 episodes, the layout moves, the moves with an alarm before the next move, their mean delay, and the
circular-shift permutation test's pooled p (gim.morl.drift)."""

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from gim.config import compose
from gim.morl.drift import SHIFT_WINDOW, DriftMonitor, circular_shift_p, detection_delays, pooled_shift_p

root = Path(sys.argv[1])


def streams(group):
    out = []
    for run in sorted((root / "morl/ts" / group / "gim_morl_drift").glob("seed*")):
        st = json.loads((run / "checkpoint/state.json").read_text())
        h = json.loads((run / "checkpoint" / st["method_dir"] / "drift.json").read_text())["history"]
        ep = pd.read_csv(run / "episodes.csv")
        out.append((run.name, [(x["episode"], x["obs"]["start_depth"]) for x in h], ep))
    return out


for overrides in [a.split(",") for a in sys.argv[2:]]:
    cfg = compose(
        [
            "method=gim_morl_drift",
            "method.drift.streams=observations",
            "method.drift.features=[start_depth]",
            *overrides,
        ]
    ).method.drift
    res = {}
    for group in ("stationary", "nonstationary"):
        n_alarms = n_eps = det = moves_n = 0
        nulls = []
        obs = []
        delays = []
        for _name, s, ep in streams(group):
            m = DriftMonitor(cfg, ("r",))
            alarms = sorted({a.episode for e, v in s for a in m.observe_observations({"start_depth": v}, e)})
            first = ep.groupby("layout").episode.min().sort_values().tolist()
            moves = [int(e) for e in first[1:]]
            n_alarms += len(alarms)
            n_eps += len(ep)
            moves_n += len(moves)
            if moves:
                d, missed = detection_delays(moves, alarms, int(np.diff(first).min()))
                det += len(d)
                delays += d
                k, p, null = circular_shift_p(moves, alarms, SHIFT_WINDOW, len(ep))
                nulls.append(null)
                obs.append(k)
        res[group] = dict(
            alarms_per_100=round(100 * n_alarms / n_eps, 2),
            moves=moves_n,
            detected=det,
            delay=round(float(np.mean(delays)), 1) if delays else None,
            pooled_p=round(pooled_shift_p(nulls, obs), 4) if nulls else None,
        )
    print(overrides, res)
