"""Does HDDPG's actor pick its critic's best skill?  A probe of finished GIM-MORL runs' last checkpoints.

    python docs/data/hddpg_actor_probe.py RUNS SCENARIO [GROUP]

For each seed of ``RUNS/morl/SCENARIO/GROUP/gim_morl`` (GROUP: stationary by default) it loads the checkpoint's
policy serving the last preference (``current``: actor and critic over the skills, ``method.critic=skills``)
and its replay buffer (relabelled, so every transition holds its skill's discounted vector return), and prints:
- the share of replay states in which the actor's skill (``mu(s)`` decoded on the skill line) is the critic's
  best (chance: one in the line's length);
- for the transitions whose skill lost on the last objective (a fire entered on SAR, an enemy met on RG; TS's
  last objective is the treasure, never negative: no such transitions), the critic's rank of the skill taken (0:
  its best) against the other transitions', and the share in which the actor would take that skill again.
The networks are the checkpoint's own, built as playback builds a coverage-set member's
(:func:`gim.morl.playback.critic_from_params`, :func:`gim.morl.playback.mu_from_params`).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch as th
from safetensors.torch import load_file

from gim.morl.hddpg import skill_index
from gim.morl.playback import critic_from_params, mu_from_params


def member_params(params: dict, member: str) -> dict:
    """One policy's parameters of a checkpoint's ``policies.safetensors`` (keys ``MEMBER/...``), unprefixed."""
    head = f"{member}/"
    return {k[len(head) :]: v for k, v in params.items() if k.startswith(head)}


def decode(values: np.ndarray, n: int) -> np.ndarray:
    """HDDPG's decoding of actions on the skill line (:func:`gim.morl.hddpg.skill_index`), on a numpy array."""
    return skill_index(th.as_tensor(values, dtype=th.float32).reshape(-1, 1), n).numpy()[:, 0]


def probe(folder: Path, member: str = "current") -> dict[str, float]:
    d = max((folder / "checkpoint").glob("method.b*"), key=lambda p: int(p.name.split(".b")[1]))
    replay = np.load(d / "replay.npz")
    params = member_params(load_file(str(d / "policies.safetensors")), member)
    n = len(replay["rewards"]) if bool(replay["full"]) else int(replay["pos"])
    obs = replay["observations"][:n, 0]
    taken_action = replay["actions"][:n, 0, 0]
    lost = replay["vector_rewards"][:n, 0, -1] < 0
    with th.no_grad():
        x = th.as_tensor(obs, dtype=th.float32)
        q = critic_from_params(params).q(x).numpy()
        k = q.shape[1]
        pick = decode(mu_from_params(params)(x).numpy()[:, 0], k)
    taken = decode(taken_action, k)
    rank = (q > q[np.arange(n), taken][:, None]).sum(axis=1)
    return {
        "skills": k,
        "transitions": n,
        "lost": int(lost.sum()),
        "actor_is_critic_best": float((pick == q.argmax(axis=1)).mean()),
        "rank_lost": float(rank[lost].mean()) if lost.any() else float("nan"),
        "rank_other": float(rank[~lost].mean()) if (~lost).any() else float("nan"),
        "actor_retakes_lost": float((pick[lost] == taken[lost]).mean()) if lost.any() else float("nan"),
    }


def main(argv: list[str]) -> int:
    if len(argv) not in (2, 3):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    group = argv[2] if len(argv) == 3 else "stationary"
    base = Path(argv[0]) / "morl" / argv[1] / group / "gim_morl"
    seeds = sorted({f.parents[2] for f in base.glob("seed*/checkpoint/method.b*/replay.npz")})
    if not seeds:
        print(f"no GIM-MORL checkpoint with a replay buffer under {base}", file=sys.stderr)
        return 2
    rows = []
    for f in seeds:
        r = probe(f)
        rows.append(r)
        print(f"{f.name}: " + ", ".join(f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items()))
    keys = ["actor_is_critic_best", "rank_lost", "rank_other", "actor_retakes_lost"]
    means = [np.mean(v) if len(v := [r[k] for r in rows if np.isfinite(r[k])]) else float("nan") for k in keys]
    print(f"mean over {len(rows)} seeds: " + ", ".join(f"{k} {m:.3f}" for k, m in zip(keys, means, strict=True)))
    print(f"chance for actor_is_critic_best: {1 / rows[0]['skills']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
