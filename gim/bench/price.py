"""What ``gim reproduce`` costs: each kind of control step measured, the budget's counts, core-hours."""

from __future__ import annotations

import time

from omegaconf import DictConfig

from gim.bench.common import _filled, box_env, env_steps_per_second
from gim.bench.throughput import bench_morl, bench_skills
from gim.config import compose
from gim.morl.methods import registry


def oracle_step_seconds(overrides: list[str], episodes: int = 2) -> float:
    """Seconds per control step of the ceiling's planner on SAR (its longest episodes), one preference."""
    import tempfile

    from gim.envs import make_env
    from gim.morl.methods import method_class

    with tempfile.TemporaryDirectory(prefix="gim-bench-") as tmp:
        cfg = compose([*overrides, "method=oracle", "scenario=sar", f"runs_dir={tmp}"])
        env = make_env(cfg)
        oracle = method_class("oracle")(cfg, env, 0, None)
        start = time.perf_counter()
        records = oracle.test_block([0.7, 0.3], episodes, 0)
        secs = time.perf_counter() - start
        oracle.close()
    return secs / max(sum(r.length for r in records), 1)


def bench_price(overrides: list[str], budgets: tuple[str, ...] = ("default", "long", "paper"), cores: int = 64) -> dict:
    """Core-hours of ``gim reproduce`` at each budget: measured cost per learning step times the budget's counts.

    Costs (seconds per control step, one thread, this machine): phase 1's practice step (a DDPG update each)
    and evaluation step (env + actor); phase 2's training step of each learner at the budget's update rate;
    the floors' step.  Counts: phase 1 ``cycles x (episodes_per_cycle + 10 skills x eval_episodes) x 150``
    per run, 2 samplers x seeds runs; phase 2 ``(train_episodes + 10 x test_episodes) x 150`` per run (an
    upper bound: TS episodes end at a treasure), per method x 3 scenarios x 2 groups x seeds; the floors and
    the ceiling (the oracle, priced at its planner's step on SAR) play the test episodes only.  Wall-clock
    hours on ``cores`` cores assume perfect packing (one job per core).
    """
    from gim.envs import make_env
    from gim.morl.methods import methods as registered

    out: dict = {}
    skills = bench_skills([*overrides, "budget=smoke"])
    practise_s = 1.0 / skills["learning_cycle_steps_per_s"]
    env = make_env(compose([*overrides, "scenario=arena"]))
    env_s = 1.0 / env_steps_per_second(env, 600)
    env.close()
    eval_s = env_s * 1.15  # the env step plus one actor forward (measured as about 15 % of a step)
    oracle_s = oracle_step_seconds(overrides)
    out["cost_s_per_step"] = {
        "phase1_practise": practise_s,
        "phase1_eval": eval_s,
        "floor": env_s * 1.15,
        "oracle": oracle_s,
    }
    learners = ("gim_morl", "im_morl", "ols", "tlo")
    for budget in budgets:
        cfg = compose([*overrides, f"budget={budget}"])
        seeds = int(cfg.budget.seeds)
        speeds = bench_morl([*overrides, f"budget={budget}"], names=learners)
        # OLS's and TLO's value estimates are part of their blocks: priced as learning steps (a bound)
        costs = {m: 1.0 / speeds[f"{m}_steps_per_s"] for m in learners}
        costs.update(practise=practise_s, eval=eval_s, floor=eval_s, oracle=oracle_s, learner=costs["gim_morl"])
        secs = run_seconds(cfg, costs)
        phase1_h = 2 * seeds * secs["skills"] / 3600
        phase2_h = 0.0
        per_method = {}
        for m in [*registered("paper"), *registered("floor"), *registered("ceiling")]:
            hours = 3 * 2 * seeds * secs[m] / 3600
            per_method[m] = round(hours, 2)
            phase2_h += hours
            out["cost_s_per_step"][f"phase2_{m}_{budget}"] = costs.get(m, oracle_s if m == "oracle" else eval_s)
        total = phase1_h + phase2_h
        out[budget] = {
            "seeds": seeds,
            "phase1_core_hours": round(phase1_h, 2),
            "phase2_core_hours": round(phase2_h, 2),
            "phase2_core_hours_per_method": per_method,
            "total_core_hours": round(total, 2),
            "wall_hours_on_2_cores": round(total / 2, 2),
            f"wall_hours_on_{cores}_cores": round(total / cores, 2),
        }
    out["cost_s_per_step"] = {k: round(v, 6) for k, v in out["cost_s_per_step"].items()}
    return out


def step_costs(overrides: list[str], steps: int = 300, updates: int = 40) -> dict[str, float]:
    """Seconds per control step on this machine, one thread, measured in a few seconds: a floor's step (the env
    step plus an actor forward, about 15 % of a step); a learner's (that plus one gradient step of phase 2's
    DDPG on a filled buffer: every learner makes one per control step); TLO's (its vector critic's update); the
    ceiling's (its planner on SAR).  SB3's work around a step is not in it, so the projection is "about"."""
    import torch

    from gim.ddpg import PolicyDDPG, make_ddpg
    from gim.envs import make_env
    from gim.morl.methods.tlo import TLODDPG

    env = make_env(compose([*overrides, "scenario=ts"]))
    env_s = 1.0 / env_steps_per_second(env, steps)
    obs_dim = int(env.observation_space.shape[0])
    env.close()

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        d = compose([*overrides, "method=im_morl"]).method.ddpg
        model = _filled(make_ddpg(PolicyDDPG, box_env(obs_dim), d, 0), 500)
        tlo = _filled(make_ddpg(TLODDPG, box_env(obs_dim), d, 0, n_objectives=2), 500, n_objectives=2)
        secs = []
        for m in (model, tlo):
            m.train(5, int(m.batch_size))
            start = time.perf_counter()
            m.train(updates, int(m.batch_size))
            secs.append((time.perf_counter() - start) / updates)
        oracle_s = oracle_step_seconds(overrides, episodes=1)
    finally:
        torch.set_num_threads(threads)
    floor = env_s * 1.15
    return {"floor": floor, "learner": floor + secs[0], "tlo": floor + secs[1], "oracle": oracle_s}


def run_seconds(cfg: DictConfig, costs: dict[str, float]) -> dict[str, float]:
    """Projected seconds of one run of each kind at ``cfg``'s budget, every episode at its full length (a TS
    episode ends sooner, at a treasure).  Phase 1: ``cycles x episodes_per_cycle`` practice episodes (a
    gradient step per control step) and ``cycles x 10 skills x eval_episodes`` evaluation episodes; phase 2:
    the training and the test episodes (the test phase learns online) for a learner, the test episodes only for
    a floor or the ceiling.  ``costs``: seconds per control step of ``learner``, ``floor`` and ``oracle``, and
    optionally of a method by its name (``tlo``...), of phase 1's ``practise`` and ``eval`` steps (default:
    a learner's and a floor's)."""
    steps = int(cfg.env.sim.episode_steps)
    sl, p = cfg.skill_learning, cfg.protocol
    test = 10 * int(p.test_episodes) * steps
    practise, evaluate = costs.get("practise", costs["learner"]), costs.get("eval", costs["floor"])
    out = {"skills": int(sl.cycles) * steps * (int(sl.episodes_per_cycle) * practise)}
    out["skills"] += int(sl.cycles) * 10 * int(sl.eval_episodes) * steps * evaluate
    for name, m in registry().items():
        if m.role == "ceiling":
            out[name] = test * costs["oracle"]
        elif m.role == "floor":
            out[name] = test * costs["floor"]
        else:
            out[name] = (int(p.train_episodes) * steps + test) * costs.get(name, costs["learner"])
    return out
