"""A single-objective SB3 DDPG on the scalarised reward: the per-weight solver of OLS (and TLO's base)."""

from __future__ import annotations

import numpy as np
import torch

from gim.ddpg import PolicyDDPG, make_ddpg
from gim.envs.wrappers import LinearScalarisation
from gim.morl.methods.base import EpisodeRecord, EpisodeRecorder
from gim.skills.trainer import stream_seed


class ScalarAgent:
    """DDPG whose policy can be (re)started at a weight from given parameters, then learn or be evaluated."""

    def __init__(self, cfg, recorder: EpisodeRecorder, seed: int, model_cls=None, wrap=None, **extra) -> None:
        self.cfg = cfg
        self.seed = int(seed)
        self.recorder = recorder
        n = recorder.unwrapped.reward_space.shape[0]
        self.env = (wrap or LinearScalarisation)(recorder, np.full(n, 1.0 / n))
        self.model = make_ddpg(model_cls or PolicyDDPG, self.env, cfg.method.ddpg, stream_seed(self.seed, 31), **extra)

    def start(self, weight: np.ndarray, params: dict | None, seed_parts: tuple[int, ...]) -> None:
        """A fresh actor-critic (loaded from ``params`` when given) serving ``weight``."""
        m = self.model
        s = stream_seed(*seed_parts)
        self.recorder.unwrapped.rebuild()  # same physics history from every checkpoint on
        m.set_random_seed(s)
        m.policy = m.policy_class(m.observation_space, m.action_space, m.lr_schedule, **m.policy_kwargs).to(m.device)
        m._create_aliases()
        if params:
            m.policy.load_state_dict(params)
        m.env.seed(stream_seed(*seed_parts, 7))
        self.env.preference = np.asarray(weight, dtype=np.float64)
        self._eval_seed = stream_seed(*seed_parts, 8)

    def learn(self, episodes: int) -> list[EpisodeRecord]:
        from stable_baselines3.common.callbacks import StopTrainingOnMaxEpisodes

        self.model.replay_buffer.reset()
        self.recorder.pop()
        self.model.learn(total_timesteps=10**9, callback=StopTrainingOnMaxEpisodes(episodes), reset_num_timesteps=True)
        return self.recorder.pop()

    def evaluate(self, episodes: int) -> list[EpisodeRecord]:
        """Deterministic episodes of the current actor (no learning)."""
        self.recorder.pop()
        actor = self.model.actor
        for e in range(episodes):
            obs, _ = self.env.reset(seed=stream_seed(self._eval_seed, e))
            done = False
            while not done:
                with torch.no_grad():
                    act = actor(torch.as_tensor(obs).unsqueeze(0)).numpy()[0]
                obs, _, term, trunc, _ = self.env.step(act)
                done = term or trunc
        return self.recorder.pop()

    def params(self) -> dict:
        return {k: v.detach().clone() for k, v in self.model.policy.state_dict().items()}

    def close(self) -> None:
        self.env.close()
