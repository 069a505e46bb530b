"""Benchmarks (``gim bench``): speed measured as ratios within one run, printed as JSON."""

from __future__ import annotations

import time

import numpy as np

from gim.config import compose


def env_steps_per_second(env, steps: int, seed: int = 0) -> float:
    """Random-action env steps per second (resets included), one thread."""
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, size=(steps, 4)).astype(np.float32)
    env.reset(seed=seed)
    start = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - start)


def camera_frames_per_second(env, frames: int, seed: int = 0) -> float:
    """Camera frames per second alone, at random free poses of the env's robot."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    poses = [env.scenario.start_pose(rng, env) for _ in range(8)]
    start = time.perf_counter()
    for k in range(frames):
        env.camera.frame(poses[k % len(poses)])
    return frames / (time.perf_counter() - start)


def bench_env(overrides: list[str], scenarios: tuple[str, ...] | None = None) -> dict:
    """Env steps/s per scenario: raycast camera (compact and image formats) against TinyRenderer."""
    import torch

    from gim.envs import make_env

    torch.set_num_threads(1)
    out: dict = {}
    from gim.envs.scenarios import scenarios as registered_scenarios

    for name in scenarios or registered_scenarios(None):
        cfg = compose([*overrides, f"scenario={name}"])
        steps = int(cfg.budget.bench_steps)
        row = {}
        for label, kwargs, n in (
            ("raycast_compact", {"camera_backend": "raycast", "obs_format": "compact"}, steps),
            ("raycast_image", {"camera_backend": "raycast", "obs_format": "image"}, steps),
            ("tiny", {"camera_backend": "tiny", "obs_format": "image"}, max(50, steps // 10)),
        ):
            env = make_env(cfg, **kwargs)
            env_steps_per_second(env, min(100, n))  # warm up
            row[f"{label}_steps_per_s"] = round(env_steps_per_second(env, n), 1)
            if label != "raycast_image":
                row[f"{label}_camera_frames_per_s"] = round(camera_frames_per_second(env, n), 1)
            env.close()
        row["raycast_over_tiny"] = round(row["raycast_compact_steps_per_s"] / row["tiny_steps_per_s"], 2)
        row["camera_raycast_over_tiny"] = round(
            row["raycast_compact_camera_frames_per_s"] / row["tiny_camera_frames_per_s"], 2
        )
        row["image_over_compact"] = round(row["raycast_image_steps_per_s"] / row["raycast_compact_steps_per_s"], 3)
        out[name] = row
    return out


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


def throwaway_library(cfg, folder):
    """A skill library of the right shapes (seeded random actors) in ``folder``: enough to time a learner that
    uses skills on a fresh clone, where no phase 1 has run.  Not kept."""
    import gymnasium as gym
    import torch

    from gim.envs import make_env
    from gim.skills.library import SkillLibrary, actor_network
    from gim.skills.rewards import SKILL_NAMES

    env = make_env(compose(["scenario=arena"]))
    obs, act = env.observation_space, env.action_space
    env.close()
    torch.manual_seed(0)
    arch = list(cfg.skill_learning.ddpg.net_arch)
    actors = {n: actor_network(obs.shape[0], act.shape[0], arch) for n in SKILL_NAMES}
    box = gym.spaces.Box(0, 1, obs.shape)
    return SkillLibrary.save(folder, actors, box, gym.spaces.Box(-1, 1, act.shape), arch, {}, {})


def _library_for_timing(cfg, folder):
    """The newest library under ``runs_dir``, or a throwaway one of the same shapes (timing only)."""
    from gim.errors import UserError
    from gim.morl.protocol import resolve_library
    from gim.skills.library import SkillLibrary

    try:
        return resolve_library(cfg)
    except UserError:
        return SkillLibrary.load(throwaway_library(cfg, folder))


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


def _update_ms(model, n: int) -> float:
    """Milliseconds per gradient step of ``model.train`` on its filled replay buffer (after a warm-up)."""
    model.train(10, model.batch_size)
    start = time.perf_counter()
    model.train(n, model.batch_size)
    return (time.perf_counter() - start) / n * 1e3


def box_env(obs_dim: int = 144, act_dim: int = 4):
    """An env of spaces only ([0, 1] observations, [-1, 1] actions, random steps): what timing an update on a
    filled replay buffer needs."""
    import gymnasium as gym

    class Spaces(gym.Env):
        observation_space = gym.spaces.Box(0.0, 1.0, (obs_dim,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)

        def reset(self, seed=None, options=None):
            return self.observation_space.sample(), {}

        def step(self, action):
            return self.observation_space.sample(), 0.0, False, False, {}

    return Spaces()


def _filled(model, transitions: int, n_objectives: int = 0, seed: int = 0):
    """Fill a model's replay buffer with random transitions of its spaces (rewards: a vector when asked)."""
    rng = np.random.default_rng(seed)
    obs_dim, act_dim = model.observation_space.shape[0], model.action_space.shape[0]
    for _ in range(transitions):
        o = rng.random((1, obs_dim), dtype=np.float32)
        info = [{"vector_reward": rng.normal(size=n_objectives)}] if n_objectives else [{}]
        model.replay_buffer.add(
            o, o, rng.uniform(-1, 1, (1, act_dim)), np.array([rng.normal()]), np.array([False]), info
        )
    return model


def update_gemms(batch: int, obs: int, act: int, hidden: list[int]) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """The matrix products of one DDPG update (critic step, then actor step), forward and backward, as
    ``((m, k), (k, n))`` shapes: what the update cannot do without.

    Critic step: the target actor and target critic forward on the next observations, the critic forward, its
    backward (weight gradients of every layer, input gradients of all but the first).  Actor step: the actor
    and the critic forward, the critic's input gradients back to the action (its weights frozen), the actor's
    weight and input gradients (not the first layer's input).
    """

    def forward(x: int, sizes: list[int]):
        dims = [x, *sizes]
        return [((batch, a), (a, b)) for a, b in zip(dims[:-1], dims[1:], strict=True)]

    def backward(x: int, sizes: list[int], weights: bool, first_input: bool):
        dims = [x, *sizes]
        out = []
        for i, (a, b) in enumerate(zip(dims[:-1], dims[1:], strict=True)):
            if weights:
                out.append(((a, batch), (batch, b)))  # dW = X^T dY
            if i > 0 or first_input:
                out.append(((batch, b), (b, a)))  # dX = dY W^T
        return out

    actor, critic = [*hidden, act], [*hidden, 1]
    g = forward(obs, actor) + forward(obs + act, critic)  # target actor, target critic (next observations)
    g += forward(obs + act, critic) + backward(obs + act, critic, weights=True, first_input=False)
    g += forward(obs, actor) + forward(obs + act, critic)  # the actor step's forward passes
    g += backward(obs + act, critic, weights=False, first_input=True)  # back to the action
    g += backward(obs, actor, weights=True, first_input=False)
    return g


def gemm_floor_ms(shapes, device: str = "cpu", repeats: int = 200) -> float:
    """Milliseconds for the products ``shapes`` alone (``torch.mm`` on preallocated operands)."""
    import torch

    ops = [(torch.rand(*a, device=device), torch.rand(*b, device=device)) for a, b in shapes]
    outs = [torch.empty(a[0], b[1], device=device) for a, b in shapes]
    for _ in range(10):
        for (x, w), o in zip(ops, outs, strict=True):
            torch.mm(x, w, out=o)
    if device == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(repeats):
        for (x, w), o in zip(ops, outs, strict=True):
            torch.mm(x, w, out=o)
    if device == "cuda":
        torch.cuda.synchronize()
    return (time.perf_counter() - start) / repeats * 1e3


def bench_update(overrides: list[str], updates: int = 200) -> dict:
    """One DDPG gradient step ([400, 300], batch 64, the 144-d observation): SB3's defaults against the
    project's learners (lean update, fused Adam, subnormals flushed), and TLO's vector-critic update against a
    scalar one, all in this process."""
    import torch
    from stable_baselines3 import DDPG

    from gim.ddpg import PolicyDDPG, make_ddpg, quiet_logger
    from gim.morl.methods.tlo import TLODDPG

    cfg = compose(overrides)
    d = cfg.skill_learning.ddpg
    torch.set_num_threads(1)
    plain_cfg = dict(d)
    plain_cfg["fused_adam"] = False
    from types import SimpleNamespace

    from gim.ddpg import resolve_device

    dev = resolve_device(cfg.compute)
    plain = _filled(make_ddpg(DDPG, box_env(), SimpleNamespace(**plain_cfg), 0, dev, lean=False), 2000)
    ours = _filled(make_ddpg(PolicyDDPG, box_env(), d, 0, dev), 2000)
    autograd = _filled(make_ddpg(PolicyDDPG, box_env(), d, 0, dev), 2000)
    autograd.manual_update = False  # the lean update's autograd path: the written-out step's baseline
    tlo = _filled(make_ddpg(TLODDPG, box_env(), d, 0, dev, n_objectives=2), 2000, n_objectives=2)
    for m in (plain, ours, autograd, tlo):
        m.set_logger(quiet_logger())
    torch.set_flush_denormal(False)
    rows = {"sb3_default_ms": [], "autograd_lean_ms": [], "ours_ms": [], "tlo_ms": [], "gemm_floor_ms": []}
    shapes = update_gemms(int(d.batch_size), 144, 4, list(d.net_arch))
    for _ in range(3):  # interleaved repeats: the machine's load changes under all four alike
        torch.set_flush_denormal(False)
        rows["sb3_default_ms"].append(_update_ms(plain, updates))
        torch.set_flush_denormal(True)
        rows["autograd_lean_ms"].append(_update_ms(autograd, updates))
        rows["ours_ms"].append(_update_ms(ours, updates))
        rows["tlo_ms"].append(_update_ms(tlo, updates))
        rows["gemm_floor_ms"].append(gemm_floor_ms(shapes, dev, updates))
    med = {k: float(np.median(v)) for k, v in rows.items()}
    return {
        "device": dev,
        **{k: round(v, 3) for k, v in med.items()},
        "gemms_per_update": len(shapes),
        "ours_speedup_over_sb3_default": round(med["sb3_default_ms"] / med["ours_ms"], 3),
        "ours_speedup_over_autograd_lean": round(med["autograd_lean_ms"] / med["ours_ms"], 3),
        "ours_over_gemm_floor": round(med["ours_ms"] / med["gemm_floor_ms"], 3),
        "tlo_over_scalar": round(med["tlo_ms"] / med["ours_ms"], 3),
    }


def bench_batched(overrides: list[str], ns: tuple[int, ...] = (1, 2, 5, 10), updates: int = 50) -> dict:
    """N independent DDPG updates (phase 2's atomic learner: [400, 300], batch 64, 144-d observation) as one
    batched step (:class:`gim.batched_ddpg.BatchedDDPG`) against N separate written-out steps in this process,
    on the same pre-drawn batches (the replay sampling, the same on both sides, is left out): updates per second
    of all N learners together, interleaved over three repeats, the median."""
    import torch

    from gim.batched_ddpg import Batch, BatchedDDPG
    from gim.ddpg import PolicyDDPG, make_ddpg, manual_ddpg_step, mlp_networks, resolve_device

    cfg = compose(["method=im_morl", *overrides])
    d = cfg.method.ddpg
    dev = resolve_device(cfg.compute)
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)

    def sync():
        if dev.startswith("cuda"):
            torch.cuda.synchronize()

    out: dict = {"device": dev}
    for n in ns:
        models = [_filled(make_ddpg(PolicyDDPG, box_env(), d, s, dev), 200, seed=s) for s in range(n)]
        nets = [mlp_networks(m) for m in models]
        samples = [m.replay_buffer.sample(int(d.batch_size)) for m in models]
        batched = BatchedDDPG.from_models(models)
        stacked = Batch.stack(samples)
        for m, net, s in zip(models, nets, samples, strict=True):  # warm-up, and Adam's state created on both sides
            manual_ddpg_step(m, net, s)
        batched.step(stacked)
        rates: dict[str, list[float]] = {"separate": [], "batched": []}
        for _ in range(3):
            sync()
            start = time.perf_counter()
            for _ in range(updates):
                for m, net, s in zip(models, nets, samples, strict=True):
                    manual_ddpg_step(m, net, s)
            sync()
            rates["separate"].append(n * updates / (time.perf_counter() - start))
            start = time.perf_counter()
            for _ in range(updates):
                batched.step(stacked)
            sync()
            rates["batched"].append(n * updates / (time.perf_counter() - start))
        sep, bat = float(np.median(rates["separate"])), float(np.median(rates["batched"]))
        out[f"n{n}"] = {
            "separate_updates_per_s": round(sep, 1),
            "batched_updates_per_s": round(bat, 1),
            "batched_over_separate": round(bat / sep, 3),
        }
    return out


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
    from gim.reproduce import run_seconds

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


def bench_startup(overrides: list[str]) -> dict:
    """Fixed cost per run: ``gim --help``; a whole smoke floor run as its own process; and inside one worker
    process (as in a sweep or ``gim reproduce``), a run's time beyond its episodes (MLflow, config, env build)."""
    import os
    import subprocess
    import sys
    import tempfile

    from gim.morl.protocol import run_protocol

    out: dict = {}
    with tempfile.TemporaryDirectory(prefix="gim-bench-") as tmp:
        env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp}/mlflow.db")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "gim.cli", "--help"], capture_output=True, env=env, check=True)
        out["help_s"] = round(time.perf_counter() - start, 3)
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "gim.cli", "morl", "run", "method=random_actions", f"runs_dir={tmp}/a"],
            capture_output=True,
            env=env,
            check=True,
        )
        out["smoke_floor_run_own_process_s"] = round(time.perf_counter() - start, 3)
        old = os.environ.get("MLFLOW_TRACKING_URI")
        os.environ["MLFLOW_TRACKING_URI"] = env["MLFLOW_TRACKING_URI"]
        try:
            times = []
            for seed in (0, 1, 2):
                cfg = compose([*overrides, "method=random_actions", f"seed={seed}", f"runs_dir={tmp}/b"])
                start = time.perf_counter()
                run_protocol(cfg, progress=False)
                times.append(time.perf_counter() - start)
            from gim.envs import make_env

            e = make_env(compose([*overrides, "scenario=ts"]))
            step_s = 1.0 / env_steps_per_second(e, 600)
            e.close()
            episodes = 10 * int(cfg.protocol.test_episodes) * int(cfg.env.sim.episode_steps)
            fixed = [t - episodes * step_s for t in times[1:]]  # the first run pays the worker's imports
        finally:
            if old is None:
                os.environ.pop("MLFLOW_TRACKING_URI", None)
            else:
                os.environ["MLFLOW_TRACKING_URI"] = old
    out["in_worker_run_s"] = round(float(np.median(times[1:])), 3)
    out["in_worker_fixed_cost_s"] = round(float(np.median(fixed)), 3)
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

    sb3_phase1 = [*SB3_DEFAULTS, "skill_learning.ddpg.fused_adam=false"]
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


def _pendulum_return(model, episodes: int = 10, seed: int = 10_000) -> float:
    """Mean undiscounted return of ``model``'s deterministic actor on Pendulum-v1 over seeded episodes."""
    import gymnasium as gym

    env = gym.make("Pendulum-v1")
    total = []
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        done, ret = False, 0.0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, r, terminated, truncated, _ = env.step(action)
            ret += float(r)
            done = terminated or truncated
        total.append(ret)
    env.close()
    return float(np.mean(total))


def bench_sanity(overrides: list[str], seeds: int = 3, steps: int = 20_000, threshold: float = -300.0) -> dict:
    """A sanity anchor for the learner: the project's DDPG (the lean path, phase 2's atomic learners' settings:
    ``method=im_morl``'s ``method.ddpg``) and plain SB3 DDPG with the same hyper-parameters and OU noise, side
    by side on Gymnasium's Pendulum-v1, ``seeds`` seeds of ``steps`` steps each; each seed's mean deterministic
    return over 10 episodes.  Passes when both sides' mean over seeds is above ``threshold`` (RLlib's tuned
    DDPG example expects about -160 in 10-20k steps)."""
    from types import SimpleNamespace

    import gymnasium as gym
    from stable_baselines3 import DDPG

    from gim.config import compose
    from gim.ddpg import PolicyDDPG, configure_torch, make_ddpg

    cfg = compose(["method=im_morl", *overrides])
    configure_torch(cfg.compute)
    d = cfg.method.ddpg
    from omegaconf import OmegaConf

    settings = OmegaConf.to_container(d, resolve=True)
    out: dict = {"steps": int(steps), "seeds": int(seeds), "threshold": threshold, "settings": settings}
    for side in ("project", "sb3"):
        returns, secs = [], []
        for s in range(int(seeds)):
            env = gym.make("Pendulum-v1")
            t0 = time.perf_counter()
            if side == "project":
                model = make_ddpg(PolicyDDPG, env, d, s, "cpu", True)
            else:  # plain SB3: its own update, acting, vector env and unfused Adam, the same hyper-parameters
                model = make_ddpg(DDPG, env, SimpleNamespace(**{**settings, "fused_adam": False}), s, "cpu", False)
            model.learn(int(steps))
            secs.append(time.perf_counter() - t0)
            returns.append(_pendulum_return(model))
            env.close()
        out[side] = {"returns": returns, "mean": float(np.mean(returns)), "seconds": secs}
    out["passed"] = bool(out["project"]["mean"] > threshold and out["sb3"]["mean"] > threshold)
    return out


#: ``gim bench NAME``: each benchmark's function, its JSON key and the overrides it starts from
BENCHMARKS: dict[str, tuple] = {
    "env": (bench_env, "env", ["budget=default"]),
    "update": (bench_update, "update", ["budget=default"]),
    "batched": (bench_batched, "batched", []),
    "step": (bench_learning_step, "learning_step", ["budget=default"]),
    "skills": (bench_skills, "skills", []),
    "startup": (bench_startup, "startup", []),
    "morl": (bench_morl, "morl", []),  # with a throwaway library on a fresh clone
    "price": (bench_price, "price", []),
    "sanity": (bench_sanity, "sanity", []),
}
#: what a bare ``gim bench`` (``make bench``) runs, in this order: all but the minutes-long sanity anchor
ALL = ("env", "update", "batched", "step", "skills", "startup", "morl", "price")


def run_benchmarks(name: str | None, overrides: list[str]) -> dict:
    """``{key: result}`` of one benchmark, or of every one in :data:`ALL` when ``name`` is None."""
    from gim.errors import UserError

    if name is not None and name not in BENCHMARKS:
        raise UserError(f"no benchmark {name!r}; choose one of {', '.join(BENCHMARKS)}")
    out = {}
    for n in ALL if name is None else (name,):
        run, key, base = BENCHMARKS[n]
        out[key] = run([*base, *overrides])
    return out
