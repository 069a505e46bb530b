"""One DDPG update against SB3's and against its products' floor; N learners batched; the Pendulum anchor."""

from __future__ import annotations

import time

import numpy as np

from gim.bench.common import _filled, box_env
from gim.config import compose


def _update_ms(model, n: int) -> float:
    """Milliseconds per gradient step of ``model.train`` on its filled replay buffer (after a warm-up)."""
    model.train(10, model.batch_size)
    start = time.perf_counter()
    model.train(n, model.batch_size)
    return (time.perf_counter() - start) / n * 1e3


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

    cfg = compose([*overrides, "skill_learning.ddpg.pre_tanh_penalty=0"])  # DDPG's step, as SB3's side computes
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


def _acting_ms(model, decisions: int, noise) -> float:
    """Milliseconds per acting decision (``_sample_action`` on a fresh observation, the noise added)."""
    rng = np.random.default_rng(0)
    obs = rng.random((decisions, 1, model.observation_space.shape[0]), dtype=np.float32)
    start = time.perf_counter()
    for o in obs:
        model._last_obs = o
        model._sample_action(0, noise, 1)
    return 1000 * (time.perf_counter() - start) / decisions


def bench_acting(overrides: list[str], decisions: int = 500, updates: int = 100) -> dict:
    """An atomic learner's acting decision (the 144-d observation, the four wheel controls, its networks):
    by its actor (the lean path, the paper's DDPG) against by its critic's best of the actor's action and the 81
    grid points (``method.acting=critic``, :mod:`gim.morl.critic_acting`), beside one gradient step, all in this
    process; ``per_control_step_ratio`` is acting plus one update, critic over actor (the env's step left out)."""
    import torch
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    from gim.ddpg import PolicyDDPG, make_ddpg, quiet_logger, resolve_device
    from gim.morl.critic_acting import CriticActingDDPG

    cfg = compose([*overrides, "method=im_morl"])
    d = cfg.method.ddpg
    torch.set_num_threads(1)
    dev = resolve_device(cfg.compute)
    actor = _filled(make_ddpg(PolicyDDPG, box_env(), d, 0, dev), 2000)
    critic = _filled(make_ddpg(CriticActingDDPG, box_env(), d, 0, dev, acting="critic"), 2000)
    for m in (actor, critic):
        m.set_logger(quiet_logger())
    noise = OrnsteinUhlenbeckActionNoise(np.zeros(4), np.full(4, 0.2))
    rows = {"actor_acting_ms": [], "critic_acting_ms": [], "update_ms": []}
    for _ in range(3):  # interleaved repeats: the machine's load changes under all three alike
        rows["actor_acting_ms"].append(_acting_ms(actor, decisions, noise))
        rows["critic_acting_ms"].append(_acting_ms(critic, decisions, noise))
        rows["update_ms"].append(_update_ms(actor, updates))
    med = {k: float(np.median(v)) for k, v in rows.items()}
    return {
        "device": dev,
        "candidates": 82,
        **{k: round(v, 3) for k, v in med.items()},
        "critic_acting_over_actor": round(med["critic_acting_ms"] / med["actor_acting_ms"], 3),
        "per_control_step_ratio": round(
            (med["critic_acting_ms"] + med["update_ms"]) / (med["actor_acting_ms"] + med["update_ms"]), 3
        ),
    }


def bench_batched(overrides: list[str], ns: tuple[int, ...] = (1, 2, 5, 10), updates: int = 50) -> dict:
    """N independent DDPG updates (phase 2's atomic learner: [400, 300], batch 64, 144-d observation) as one
    batched step (:class:`gim.batched_ddpg.BatchedDDPG`) against N separate written-out steps in this process,
    on the same pre-drawn batches (the replay sampling, the same on both sides, is left out): updates per second
    of all N learners together, interleaved over three repeats, the median."""
    import torch

    from gim.batched_ddpg import Batch, BatchedDDPG
    from gim.ddpg import PolicyDDPG, make_ddpg, resolve_device
    from gim.ddpg_step import manual_ddpg_step, mlp_networks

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
