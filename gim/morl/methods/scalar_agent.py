"""A single-objective SB3 DDPG on the scalarised reward: the per-weight solver of OLS (and TLO's base)."""

from __future__ import annotations

import numpy as np

from gim.ddpg import (
    PolicyDDPG,
    deterministic_actor,
    learn_episodes,
    make_ddpg,
    prepare_replay,
)
from gim.envs.wrappers import LinearScalarisation
from gim.morl.critic_acting import CriticActing, CriticActingDDPG, acting_of
from gim.morl.methods.base import EpisodeRecord, EpisodeRecorder, estimate_split, fresh_policy, play
from gim.morl.replay import RelabellingReplayBuffer
from gim.runs import stream_seed


class ScalarAgent:
    """DDPG whose policy can be (re)started at a weight from given parameters, then learn or be evaluated.

    Its replay buffer follows ``protocol.relabel_replay`` as IM-MORL's and
    GIM-MORL's do: kept across blocks with every reward relabelled for the
    weight served now (a vector-critic model such as TLO's keeps the vectors
    themselves), or emptied at every block.
    """

    def __init__(
        self, cfg, recorder: EpisodeRecorder, seed: int, device: str, model_cls=None, wrap=None, **extra
    ) -> None:
        self.cfg = cfg
        self.seed = int(seed)
        self.recorder = recorder
        n = recorder.unwrapped.reward_space.shape[0]
        self.env = (wrap or LinearScalarisation)(recorder, np.full(n, 1.0 / n))
        self.relabel = bool(cfg.protocol.relabel_replay)
        cls = model_cls or PolicyDDPG
        if acting_of(cfg) == "critic":  # by the critic's best candidate (gim.morl.critic_acting)
            cls = CriticActingDDPG if cls is PolicyDDPG else cls
            if not issubclass(cls, CriticActing):
                raise ValueError(f"{cls.__name__} cannot act by its critic")
            extra = dict(extra, acting="critic")
        if self.relabel and "replay_buffer_class" not in extra and issubclass(cls, PolicyDDPG):
            extra = dict(
                extra,
                replay_buffer_class=RelabellingReplayBuffer,
                replay_buffer_kwargs={"n_objectives": n, "info_key": "vector_reward", "weights": self.env},
            )
        lean = bool(cfg.compute.lean_update)
        self.model = make_ddpg(cls, self.env, cfg.method.ddpg, stream_seed(self.seed, 31), device, lean, **extra)
        self.learning_starts = int(self.model.learning_starts)

    def start(self, weight: np.ndarray, params: dict | None, seed_parts: tuple[int, ...]) -> None:
        """A fresh actor-critic (loaded from ``params`` when given) serving ``weight``."""
        m = self.model
        s = stream_seed(*seed_parts)
        self.recorder.unwrapped.rebuild()  # same physics history from every checkpoint on
        fresh_policy(m, s)
        if params:
            m.policy.load_state_dict(params)
        m.env.seed(stream_seed(*seed_parts, 7))
        self.env.preference = np.asarray(weight, dtype=np.float64)  # the relabelling buffer reads it from here
        self._eval_seed = stream_seed(*seed_parts, 8)

    def learn(self, episodes: int) -> list[EpisodeRecord]:
        prepare_replay(self.model, self.relabel, self.learning_starts)
        self.recorder.pop()
        learn_episodes(self.model, episodes)
        return self.recorder.pop()

    def learn_and_estimate(self, episodes: int, estimate_episodes: int) -> tuple[list[EpisodeRecord], np.ndarray]:
        """A training block of ``episodes`` protocol episodes and the policy's value vector.

        The value-estimate episodes come out of the block, so OLS and TLO play exactly the training
        episodes every method plays: ``episodes - k`` learning episodes, then ``k``
        (:func:`gim.morl.methods.base.estimate_split`) deterministic ones whose mean vector return is the
        value; with ``k = 0`` it is the mean vector return of the learning episodes.  Their transitions are
        stored and trained on (:meth:`_estimate`), so OLS and TLO make the same gradient steps from the same
        data as every learner.
        """
        k = estimate_split(episodes, estimate_episodes)
        records = self.learn(int(episodes) - k)
        estimates = self._estimate(k) if k else []
        value = np.mean([r.vector_return for r in (estimates or records)], axis=0)
        return records + estimates, value

    def _estimate(self, episodes: int) -> list[EpisodeRecord]:
        """``episodes`` deterministic episodes (the actor without noise) of the block's policy, through SB3's own
        loop so that their transitions enter the replay buffer like every other; their gradient steps (one per
        control step, as every learner's) come after them, so the value measured is the block's policy's."""
        m = self.model
        noise, gradient_steps = m.action_noise, m.gradient_steps
        m.action_noise, m.gradient_steps = None, 0
        try:
            self.recorder.pop()
            learn_episodes(m, episodes)
            estimates = self.recorder.pop()
        finally:
            m.action_noise, m.gradient_steps = noise, gradient_steps
        for r in estimates:
            r.kind = "value_estimate"
        steps = sum(r.length for r in estimates) * max(int(gradient_steps), 0) // int(m.train_freq.frequency)
        if steps and m.replay_buffer.size() >= max(int(m.learning_starts), int(m.batch_size)):
            m.train(gradient_steps=steps, batch_size=m.batch_size)
        return estimates

    def evaluate(self, episodes: int, bookkeeping: bool = True) -> list[EpisodeRecord]:
        """Deterministic episodes of the current actor (no learning).

        ``bookkeeping``: a value estimate (current layout, not protocol
        episodes); False: protocol episodes (a test block served without learning).
        """
        seeds = [stream_seed(self._eval_seed, e) for e in range(episodes)]
        act = deterministic_actor(self.model)
        if not bookkeeping:
            self.recorder.pop()
            play(self.env, act, seeds)
            return self.recorder.pop()
        with self.recorder.bookkeeping():
            play(self.env, act, seeds)
        return list(self.recorder.finished_bookkeeping[-episodes:])

    def params(self) -> dict:
        return {k: v.detach().clone() for k, v in self.model.policy.state_dict().items()}

    def save_replay(self, folder) -> None:
        if self.relabel:
            self.model.replay_buffer.save_arrays(folder / "replay.npz")

    def load_replay(self, folder) -> None:
        if self.relabel:
            self.model.replay_buffer.load_arrays(folder / "replay.npz")

    def close(self) -> None:
        self.env.close()
