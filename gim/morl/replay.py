"""Replay buffers that keep each transition's vector reward.

``VectorRewardReplayBuffer`` hands the vector to the learner (TLO's vector
critic).  ``RelabellingReplayBuffer`` hands it back scalarised with the
preference being served now, so experience gathered under one preference
keeps teaching after the preference changes.

Project choice (``protocol.relabel_replay``, on except at the paper budget):
the paper's Algorithm 2 starts every HDDPG call with an empty replay buffer.
With the paper's 25-episode preference blocks that leaves thousands of
transitions per block; at the default budget's few episodes per block it left
the critic almost nothing (a 2-episode test block never reached
``learning_starts``).  DDPG is off-policy and the reward is linear in the
preference, so relabelling old transitions with the current ``P`` is exact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer

from gim.checkpoint import load_replay, save_replay


def replay_states(buffer, n: int = 2000) -> np.ndarray:
    """Up to ``n`` evenly spaced observations of an SB3 replay buffer of one env (oldest to newest), for the
    end-of-run metrics that read the states a learner trained on."""
    size = buffer.size()
    if not size:
        return np.zeros((0, *buffer.obs_shape), dtype=buffer.observations.dtype)
    return buffer.observations[np.linspace(0, size - 1, num=min(size, n)).astype(int), 0]


class VectorRewardReplayBuffer(ReplayBuffer):
    """SB3's replay buffer plus each transition's vector reward (``info[info_key]``)."""

    def __init__(self, *args, n_objectives: int = 2, info_key: str = "vector_reward", **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.info_key = info_key
        self.vector_rewards = np.zeros((self.buffer_size, self.n_envs, n_objectives), dtype=np.float32)

    def add(self, obs, next_obs, action, reward, done, infos) -> None:
        pos = self.pos
        super().add(obs, next_obs, action, reward, done, infos)
        self.vector_rewards[pos] = np.array([info[self.info_key] for info in infos])

    def _get_samples(self, batch_inds, env=None):
        data = super()._get_samples(batch_inds, env)
        vec = self.to_torch(self.vector_rewards[batch_inds, 0, :])
        return data._replace(rewards=vec)

    # -- checkpoints without pickle: the one buffer format (gim.checkpoint) -------
    def save_arrays(self, path: Path) -> None:
        save_replay(self, path)

    def load_arrays(self, path: Path) -> None:
        load_replay(self, path)


class _OwnWeight:
    """The preference of a buffer built without an env to read it from (1/n each until set)."""

    def __init__(self, n: int) -> None:
        self.preference = np.full(n, 1.0 / n)


class RelabellingReplayBuffer(VectorRewardReplayBuffer):
    """Samples carry ``preference . vector_reward``: the reward under the preference served now.

    The preference has one owner: ``weights``, the env wrapper that scalarises the learner's reward
    (:class:`~gim.envs.wrappers.LinearScalarisation`, GIM-MORL's skill execution); the buffer reads its
    ``preference`` at every sample and keeps no copy.  Built alone (no ``weights``), it owns one, 1/n each."""

    def __init__(self, *args, weights=None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.weights = weights if weights is not None else _OwnWeight(self.vector_rewards.shape[2])

    @property
    def preference(self) -> np.ndarray:
        return self.weights.preference

    @preference.setter
    def preference(self, value) -> None:
        self.weights.preference = np.asarray(value, dtype=np.float64)

    def _get_samples(self, batch_inds, env=None):
        data = ReplayBuffer._get_samples(self, batch_inds, env)
        scal = self.vector_rewards[batch_inds, 0, :].astype(np.float64) @ self.preference
        return data._replace(rewards=self.to_torch(scal.astype(np.float32).reshape(-1, 1)))
