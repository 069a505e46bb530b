"""Replay a drift-aware run's recorded streams (each protocol episode's observation summary and served return,
from its checkpoint history) through the project's DriftMonitor with other detector settings, fed in the order
a resume feeds them.  Until an alarm, drift-aware GIM-MORL plays exactly as GIM-MORL, so replayed on a run
that raised no alarm, the alarms are those a live run would raise up to its first (the start view, which does
not depend on the policy, exactly throughout).

    python docs/data/drift_replay.py runs/drift-8b2b7fb/startview \
        method.drift.streams=observations,method.drift.features=[start_depth] \
        method.drift.streams=observations,method.drift.features=[start_depth],method.drift.detector=page_hinkley ...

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
        out.append((run.name, h, ep))
    return out


for overrides in [a.split(",") for a in sys.argv[2:]]:
    cfg = compose(["method=gim_morl_drift", *overrides]).method.drift
    res = {}
    for group in ("stationary", "nonstationary"):
        n_alarms = n_eps = det = moves_n = 0
        nulls = []
        obs = []
        delays = []
        for _name, s, ep in streams(group):
            m = DriftMonitor(cfg, tuple(sorted({x["region"] for x in s})))
            raised = []
            for x in s:
                raised += m.observe_observations(x["obs"], x["episode"])
                raised += m.observe_return(x["region"], x["return"], x["episode"], x.get("preference"))
            alarms = sorted({a.episode for a in raised})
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
