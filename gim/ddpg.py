"""The one place an SB3 DDPG-family model is built from a ``DDPGConfig`` (skills, IM-MORL, OLS, TLO, HDDPG)."""

from __future__ import annotations

import numpy as np
from stable_baselines3 import DDPG


class ActsFromTheStart:
    """Mixin: explore with ``mu(s) + N`` from the first step, as Algorithm 2 does.

    SB3's off-policy algorithms act uniformly at random until ``learning_starts``
    steps have passed.  Phase 2 restarts learning at every preference block
    (``reset_num_timesteps=True``), often from bootstrapped parameters, so that
    warm-up would throw the bootstrapped policy away: a test block shorter than
    ``learning_starts`` would be pure uniform random actions.  Here
    ``learning_starts`` only delays the first gradient step.
    """

    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        return super()._sample_action(0, action_noise, n_envs)


class PolicyDDPG(ActsFromTheStart, DDPG):
    """SB3's DDPG acting with its policy from the first step (IM-MORL, OLS)."""


def prepare_replay(model, relabel: bool, learning_starts: int) -> None:
    """Before a preference block's ``learn()``, the same rule for every phase-2 learner.

    ``relabel`` (``protocol.relabel_replay``): the buffer is kept, its rewards
    relabelled with the preference served now, and updates begin at once when
    it already holds ``learning_starts`` transitions; otherwise it is emptied
    (Algorithm 2's initialisation).
    """
    if relabel:
        model.learning_starts = 0 if model.replay_buffer.size() >= learning_starts else learning_starts
    else:
        model.learning_starts = learning_starts
        model.replay_buffer.reset()


def deterministic_actor(model):
    """``obs -> action`` with the model's actor and no noise (a policy served without learning)."""
    import torch

    actor = model.actor

    def act(obs):
        with torch.no_grad():
            return actor(torch.as_tensor(obs).unsqueeze(0)).numpy()[0]

    return act


def quiet_logger():
    """An SB3 logger with no outputs (SB3's default creates an empty ``/tmp/SB3-<date>`` folder per learn())."""
    from stable_baselines3.common.logger import Logger

    return Logger(folder=None, output_formats=[])


def make_ddpg(cls, env, d, seed: int, **extra):
    """``cls("MlpPolicy", env, ...)`` with the config's hyper-parameters and Ornstein-Uhlenbeck noise."""
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    n_act = env.action_space.shape[0]
    noise = OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(n_act),
        sigma=float(d.ou_sigma) * np.ones(n_act),
        theta=float(d.ou_theta),
        dt=float(d.ou_dt),
    )
    model = cls(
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
    model.set_logger(quiet_logger())
    return model
