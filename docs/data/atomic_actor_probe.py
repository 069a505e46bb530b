"""Do the atomic learners' actors maximise their critics?  A probe of finished IM-MORL, OLS and TLO runs.

    python docs/data/atomic_actor_probe.py RUNS SCENARIO [GROUP]

The counterpart, for the learners over the four wheel controls, of ``hddpg_actor_probe.py`` (which found HDDPG's
actor picking its critic's best skill in 10-42 % of the replay states, and led to ``method.acting=critic`` for
GIM-MORL alone).  Their actions are continuous, so there is no exact best action to compare with; the probe
compares the actor's action with the 81 points of the grid {-1, 0, 1}^4 of the action box, through the actor's
own critic, on 2,000 evenly spaced states of the run's last replay buffer (as ``hddpg_actor_follows_critic``
samples them).  A perfect maximiser of its critic is never beaten by a grid point.  Per seed and method (the
policies of the last checkpoint: IM-MORL's ``current``, every OLS member, every TLO member; TLO's critic is scored
by its own actor objective, ``clamp(q_primary, max=threshold) + c * q_secondary``), it prints:
- ``beaten``: the share of states at which some grid point has a higher value than the actor's action;
- ``rank``: the actor's mean rank among the 82 candidates (0: the best), as a share of 81;
- ``left``: the mean value the actor leaves to the best candidate, as a share of the grid's value range there.
The networks are the checkpoint's own, built as playback builds a coverage-set member's
(:func:`gim.morl.playback.critic_from_params`, :func:`gim.morl.playback.mu_from_params`).
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import torch as th
import yaml
from safetensors.torch import load_file

from gim.morl.methods.tlo import tlo_objective
from gim.morl.playback import critic_from_params, mu_from_params

GRID = th.tensor(list(itertools.product((-1.0, 0.0, 1.0), repeat=4)))  # 81 actions of the box's grid


def members(params: dict) -> dict[str, dict]:
    """A checkpoint's ``policies.safetensors`` (keys ``MEMBER/...``) as MEMBER -> its unprefixed parameters."""
    out: dict[str, dict] = {}
    for k, v in params.items():
        head, rest = k.split("/", 1)
        out.setdefault(head, {})[rest] = v
    return out


def score_fn(method: str, member: str, cfg: dict):
    """The scalar a method's actor maximises, from its critic's outputs (``q``: states x outputs)."""
    if method != "tlo":
        return lambda q: q[..., 0]
    primary, c = int(cfg["scenario"]["tlo_objective"]), float(cfg["method"]["c"])
    thresholds = [float(t) for t in cfg["scenario"]["tlo_thresholds"]] or [0.0]
    threshold = thresholds[int(member.lstrip("t"))]
    return lambda q: tlo_objective(q, primary, threshold, c)


def probe_member(params: dict, obs: th.Tensor, score) -> dict[str, float]:
    """``beaten``, ``rank`` and ``left`` (the module's docstring) of one actor-critic on the states ``obs``."""
    q = critic_from_params(params).q
    with th.no_grad():
        mu = mu_from_params(params)(obs)  # states x 4
        n, k = obs.shape[0], GRID.shape[0]
        grid_obs = obs.repeat_interleave(k, dim=0)
        grid_act = GRID.repeat(n, 1)
        v_grid = score(q(th.cat([grid_obs, grid_act], dim=1))).reshape(n, k)
        v_mu = score(q(th.cat([obs, mu], dim=1)))
    best, worst = v_grid.max(dim=1).values, v_grid.min(dim=1).values
    spread = (best - worst).clamp(min=1e-12)
    return {
        "beaten": float((best > v_mu).float().mean()),
        "rank": float(((v_grid > v_mu[:, None]).sum(dim=1).float() / k).mean()),
        "left": float(((best - v_mu).clamp(min=0) / spread).mean()),
    }


def probe(folder: Path, method: str) -> dict[str, float]:
    d = max((folder / "checkpoint").glob("method.b*"), key=lambda p: int(p.name.split(".b")[1]))
    replay = np.load(d / "replay.npz")
    n = len(replay["rewards"]) if bool(replay["full"]) else int(replay["pos"])
    idx = np.linspace(0, n - 1, num=min(n, 2000)).astype(int)
    obs = th.as_tensor(replay["observations"][idx, 0], dtype=th.float32)
    cfg = yaml.safe_load((folder / "config.yaml").read_text())
    policies = members(load_file(str(d / "policies.safetensors")))
    chosen = {"current": policies["current"]} if method == "im_morl" else policies
    rows = [probe_member(p, obs, score_fn(method, name, cfg)) for name, p in sorted(chosen.items())]
    return {key: float(np.mean([r[key] for r in rows])) for key in ("beaten", "rank", "left")} | {"members": len(rows)}


def main(argv: list[str]) -> int:
    if len(argv) not in (2, 3):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    group = argv[2] if len(argv) == 3 else "stationary"
    th.set_num_threads(1)
    found = False
    for method in ("im_morl", "ols", "tlo"):
        base = Path(argv[0]) / "morl" / argv[1] / group / method
        seeds = sorted(
            {f.parents[2] for f in base.glob("seed*/checkpoint/method.b*/replay.npz")}, key=lambda p: int(p.name[4:])
        )
        if not seeds:
            continue
        found = True
        rows = []
        for f in seeds:
            r = probe(f, method)
            rows.append(r)
            print(
                f"{method} {f.name}: "
                + ", ".join(f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items())
            )
        means = {k: np.mean([r[k] for r in rows]) for k in ("beaten", "rank", "left")}
        print(f"{method}, mean over {len(rows)} seeds: " + ", ".join(f"{k} {v:.3f}" for k, v in means.items()))
    if not found:
        print(
            f"no IM-MORL, OLS or TLO checkpoint with a replay buffer under {Path(argv[0]) / 'morl' / argv[1] / group}",
            file=sys.stderr,
        )
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
