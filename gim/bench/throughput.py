"""Learning throughput: the skill cycle, phase 2's learners, and learning steps against SB3's defaults."""

from __future__ import annotations

import time

import numpy as np

from gim.bench.common import _library_for_timing
from gim.config import compose


def bench_skills(overrides: list[str], episodes: int = 4) -> dict:
    """Skill-training env steps/s (DDPG updates included): the learning cycle's against plain SB3 DDPG."""
    import torch
    from stable_baselines3 import DDPG
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    from gim.ddpg import quiet_logger
    from gim.skills.env import SkillEnv
    from gim.skills.trainer import SkillTrainer

    torch.set_num_threads(1)
    cfg = compose([*overrides, "skill_learning.ddpg.learning_starts=150"])
    steps = episodes * int(cfg.env.sim.episode_steps)
    trainer = SkillTrainer(cfg)
    trainer.practise(0, 0)  # warm-up: fills past learning_starts
    start = time.perf_counter()
    for c in range(1, 1 + max(1, episodes // int(cfg.skill_learning.episodes_per_cycle))):
        trainer.practise(c, 0)
    ours_steps = (
        max(1, episodes // int(cfg.skill_learning.episodes_per_cycle))
        * int(cfg.skill_learning.episodes_per_cycle)
        * int(cfg.env.sim.episode_steps)
    )
    ours = ours_steps / (time.perf_counter() - start)
    trainer.close()
    torch.set_flush_denormal(False)  # plain SB3 as it comes: SB3's defaults
    d = cfg.skill_learning.ddpg
    env = SkillEnv("move_forward")
    plain = DDPG(
        "MlpPolicy",
        env,
        learning_rate=float(d.learning_rate),
        buffer_size=int(d.buffer_size),
        learning_starts=150,
        batch_size=int(d.batch_size),
        policy_kwargs={"net_arch": list(d.net_arch)},
        action_noise=OrnsteinUhlenbeckActionNoise(np.zeros(4), 0.2 * np.ones(4)),
        seed=0,
        device="cpu",
    )
    plain.set_logger(quiet_logger())
    plain.learn(int(cfg.env.sim.episode_steps))
    start = time.perf_counter()
    plain.learn(steps, reset_num_timesteps=False)
    base = steps / (time.perf_counter() - start)
    env.close()
    torch.set_flush_denormal(True)
    return {
        "learning_cycle_steps_per_s": round(ours, 1),
        "plain_sb3_ddpg_steps_per_s": round(base, 1),
        "ratio": round(ours / base, 3),
    }


def bench_morl(overrides: list[str], blocks: int = 2, names: tuple[str, ...] = ("gim_morl", "im_morl")) -> dict:
    """Training throughput (env steps/s, updates included) of phase-2 learners on TS (GIM-MORL with the newest
    library, or a throwaway one of the same shapes on a fresh clone)."""
    import tempfile
    from pathlib import Path

    import torch

    from gim.envs import make_env
    from gim.morl.methods import method_class

    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    out = {}
    tmp = tempfile.TemporaryDirectory(prefix="gim-bench-")
    for name in names:
        cfg = compose([*overrides, f"method={name}", "scenario=ts", "protocol.episodes_per_preference=2"])
        env = make_env(cfg)
        library = _library_for_timing(cfg, Path(tmp.name) / "library") if name == "gim_morl" else None
        method = method_class(name)(cfg, env, 0, library)
        method.train_block(0, 2)  # warm-up
        start = time.perf_counter()
        n = 0
        for b in range(1, 1 + blocks):
            _, records = method.train_block(b, 2)
            n += sum(r.length for r in records)
        out[f"{name}_steps_per_s"] = round(n / (time.perf_counter() - start), 1)
        method.close()
    tmp.cleanup()
    if "gim_morl" in names and "im_morl" in names:
        out["gim_over_im"] = round(out["gim_morl_steps_per_s"] / out["im_morl_steps_per_s"], 2)
    return out


#: SB3's defaults: its own ``train()``, acting and vector env, subnormal floats kept (with Adam unfused)
SB3_DEFAULTS = ["compute.flush_denormal=false", "compute.lean_update=false"]


def bench_learning_step(overrides: list[str], repeats: int = 5) -> dict:
    """Control steps per second with learning, the project's settings against SB3's defaults (SB3's update,
    acting and vector env, Adam unfused, subnormals kept), in this process, interleaved: phase 1's practice
    (one cycle), IM-MORL's training block and GIM-MORL's (HDDPG at one gradient step per control step, i.e.
    ``skill_steps`` per decision; the newest library or a throwaway one), each one block of the budget's
    ``episodes_per_preference`` on TS.  The ratios are the median over repeats of each repeat's pair (ours /
    SB3's), with their range."""
    import tempfile
    from pathlib import Path

    import torch

    from gim.envs import make_env
    from gim.morl.methods import method_class
    from gim.skills.trainer import SkillTrainer

    tmp = tempfile.TemporaryDirectory(prefix="gim-bench-")

    def phase1(extra):
        cfg = compose([*overrides, *extra, "skill_learning.ddpg.learning_starts=150"])
        trainer = SkillTrainer(cfg)
        torch.set_flush_denormal(bool(cfg.compute.flush_denormal))
        trainer.practise(0, 0)  # past learning_starts
        start = time.perf_counter()
        trainer.practise(1, 0)
        steps = int(cfg.skill_learning.episodes_per_cycle) * int(cfg.env.sim.episode_steps)
        trainer.close()
        return steps / (time.perf_counter() - start)

    def block(name, extra):
        cfg = compose([*overrides, *extra, f"method={name}", "scenario=ts"])
        env = make_env(cfg)
        library = _library_for_timing(cfg, Path(tmp.name) / "library") if name == "gim_morl" else None
        method = method_class(name)(cfg, env, 0, library)
        torch.set_flush_denormal(bool(cfg.compute.flush_denormal))
        method.train_block(0, 2)  # past learning_starts
        start = time.perf_counter()
        _, records = method.train_block(1, int(cfg.protocol.episodes_per_preference))  # one block of the budget
        rate = sum(r.length for r in records) / (time.perf_counter() - start)
        method.close()
        return rate

    # SB3's train() has DDPG's loss only: its side runs without phase 1's pre-tanh bound
    sb3_phase1 = [*SB3_DEFAULTS, "skill_learning.ddpg.fused_adam=false", "skill_learning.ddpg.pre_tanh_penalty=0"]
    sb3_phase2 = [*SB3_DEFAULTS, "method.ddpg.fused_adam=false"]
    kinds = (
        ("phase1", phase1, sb3_phase1),
        ("im_morl", lambda extra: block("im_morl", [*extra, "method.ddpg.learning_starts=150"]), sb3_phase2),
        ("gim_morl", lambda extra: block("gim_morl", extra), sb3_phase2),
    )
    rates: dict[str, list[float]] = {f"{k}_{side}": [] for k, _, _ in kinds for side in ("sb3", "ours")}
    for r in range(repeats):
        for kind, run, sb3 in kinds:
            # the two sides back to back, in alternating order (what the first of a pair pays falls on both)
            for side in ("sb3", "ours") if r % 2 == 0 else ("ours", "sb3"):
                rates[f"{kind}_{side}"].append(run(sb3 if side == "sb3" else []))
    tmp.cleanup()
    torch.set_flush_denormal(True)
    med = {k: float(np.median(v)) for k, v in rates.items()}
    out = {f"{k}_steps_per_s": round(v, 1) for k, v in med.items()}
    for kind, _, _ in kinds:
        # each repeat's pair measured seconds apart: their ratio is less exposed to a shared machine's swings
        paired = np.array(rates[f"{kind}_ours"]) / np.array(rates[f"{kind}_sb3"])
        out[f"{kind}_ratio"] = round(float(np.median(paired)), 3)
        out[f"{kind}_ratio_range"] = [round(float(paired.min()), 3), round(float(paired.max()), 3)]
    out["repeats"] = repeats
    return out


def bench_capql(overrides: list[str], repeats: int = 3) -> dict:
    """CAPQL's cost per control step against the project's DDPG, in this process, interleaved: one training
    block of the budget's ``episodes_per_preference`` TS episodes each, past ``learning_starts``, both at one
    gradient step per control step (CAPQL: MORL-Baselines' ``update()`` over two preference-conditioned
    critics; IM-MORL: the lean DDPG update).  Needs the optional extra (MORL-Baselines)."""
    from gim.envs import make_env
    from gim.morl.methods import method_class
    from gim.morl.preflight import check_requirements

    check_requirements(method_class("capql"))

    def block(name):
        cfg = compose([*overrides, f"method={name}", "scenario=ts"])
        method = method_class(name)(cfg, make_env(cfg), 0)
        method.train_block(0, 2)  # past learning_starts (100 control steps for both)
        start = time.perf_counter()
        _, records = method.train_block(1, int(cfg.protocol.episodes_per_preference))
        rate = sum(r.length for r in records) / (time.perf_counter() - start)
        method.close()
        return rate

    rates: dict[str, list[float]] = {"capql": [], "im_morl": []}
    for r in range(repeats):
        for name in ("capql", "im_morl") if r % 2 == 0 else ("im_morl", "capql"):
            rates[name].append(block(name))
    paired = np.array(rates["im_morl"]) / np.array(rates["capql"])
    return {
        "capql_steps_per_s": round(float(np.median(rates["capql"])), 1),
        "im_morl_steps_per_s": round(float(np.median(rates["im_morl"])), 1),
        "capql_cost_over_ddpg": round(float(np.median(paired)), 2),  # seconds per CAPQL step / per DDPG step
        "capql_cost_over_ddpg_range": [round(float(paired.min()), 2), round(float(paired.max()), 2)],
        "repeats": repeats,
    }
