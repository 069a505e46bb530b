"""The one place an SB3 DDPG-family model is built from a ``DDPGConfig`` (skills, IM-MORL, OLS, TLO, HDDPG)."""

from __future__ import annotations

import numpy as np


def make_ddpg(cls, env, d, seed: int, **extra):
    """``cls("MlpPolicy", env, ...)`` with the config's hyper-parameters and Ornstein-Uhlenbeck noise."""
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    n_act = env.action_space.shape[0]
    noise = OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(n_act), sigma=float(d.ou_sigma) * np.ones(n_act), theta=float(d.ou_theta)
    )
    return cls(
        "MlpPolicy",
        env,
        learning_rate=float(d.learning_rate),
        buffer_size=int(d.buffer_size),
        learning_starts=int(d.learning_starts),
        batch_size=int(d.batch_size),
        tau=float(d.tau),
        gamma=float(d.gamma),
        train_freq=int(d.train_freq),
        gradient_steps=int(d.gradient_steps),
        action_noise=noise,
        policy_kwargs={"net_arch": list(d.net_arch)},
        seed=seed,
        device="cpu",
        **extra,
    )
