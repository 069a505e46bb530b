"""Thresholded lexicographic ordering (TLO; Gabor, Kalmar, Szepesvari 1998; Vamplew's reference ordering).

The ordering: objectives are compared in priority order by
``min(Q_i, tau_i)``; the last objective is unthresholded; remaining ties are
broken by the raw values in priority order (a tabular TLO learner in
``tests/tabular.py`` checks it on deep-sea-treasure).  For the
robot scenarios a DDPG with a vector critic (one head per objective) learns
an actor that maximises ``min(Q_primary, tau) + c * Q_secondary``, one policy
per threshold of the scenario's grid (``scenario.tlo_thresholds`` on
``scenario.tlo_objective``).  The thresholds are compared with the critic's
return-to-go, not with the return accumulated so far (the usual deep-TLO
approximation).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
import torch.nn.functional as F
from stable_baselines3 import DDPG
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from gim.ddpg import ActsFromTheStart, LeanActing, no_grad_for
from gim.ddpg_step import manual_ddpg_step, mlp_networks, soft_update, target_pairs
from gim.morl.coverage_set import CoverageMember
from gim.morl.critic_acting import CriticActing, acting_metrics, acting_of
from gim.morl.methods.base import TEST_STREAM, TRAIN_STREAM, Method, best_by_value, serve_and_adapt
from gim.morl.replay import VectorRewardReplayBuffer


class VectorCritic(ContinuousCritic):
    """A critic with one network and an ``n_objectives``-wide head: ``Q(s, a)`` for every objective at once.

    SB3's ``n_critics`` would build one whole network per objective (TLO's
    update then cost 1.8x a scalar DDPG's); here the objectives share the
    hidden layers.  ``forward`` returns one ``(batch, 1)`` tensor per
    objective, as SB3's critics do.
    """

    def __init__(self, *args, n_objectives: int = 2, **kwargs) -> None:
        kwargs["n_critics"] = 1
        super().__init__(*args, **kwargs)
        self.n_objectives = int(n_objectives)
        action_dim = get_action_dim(self.action_space)
        features_dim, net_arch = kwargs["features_dim"], kwargs["net_arch"]
        activation = kwargs.get("activation_fn", nn.ReLU)
        net = nn.Sequential(*create_mlp(features_dim + action_dim, self.n_objectives, net_arch, activation))
        self.qf0 = net
        self.q_networks = [net]

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        return tuple(th.split(self.qf0(th.cat([features, actions], dim=1)), 1, dim=1))


class TLOPolicy(TD3Policy):
    """SB3's TD3 policy with the :class:`VectorCritic`."""

    def __init__(self, *args, n_objectives: int = 2, **kwargs) -> None:
        self.n_objectives = int(n_objectives)
        super().__init__(*args, **kwargs)

    def make_critic(self, features_extractor=None) -> VectorCritic:
        kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return VectorCritic(**kwargs, n_objectives=self.n_objectives).to(self.device)


def tlo_objective(q: th.Tensor, primary: int, threshold: float, c: float) -> th.Tensor:
    """TLO's actor objective per row of the critic's outputs ``q`` (batch x objectives): ``clamp(q_primary,
    max=threshold) + c * sum of the other objectives' q``."""
    secondary = [i for i in range(q.shape[1]) if i != primary]
    return th.clamp(q[:, primary], max=threshold) + c * q[:, secondary].sum(dim=1)


class TLODDPG(ActsFromTheStart, LeanActing, DDPG):
    """DDPG with a vector critic (one network, one output per objective) and the TLO actor objective."""

    policy_aliases = {"MlpPolicy": TLOPolicy}

    def __init__(
        self, policy, env, n_objectives: int = 2, primary: int = 0, threshold: float = 0.0, c: float = 0.01, **kwargs
    ) -> None:
        self.n_objectives, self.primary, self.threshold, self.c = int(n_objectives), int(primary), float(threshold), c
        kwargs.setdefault("policy_kwargs", {})
        kwargs["policy_kwargs"] = dict(kwargs["policy_kwargs"], n_objectives=self.n_objectives)
        kwargs["replay_buffer_class"] = VectorRewardReplayBuffer
        kwargs["replay_buffer_kwargs"] = {"n_objectives": self.n_objectives}
        super().__init__(policy, env, **kwargs)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """TLO's update, lean as :class:`gim.ddpg.LeanUpdate` is: no critic weight gradients in the actor's
        backward pass, one ``_foreach`` soft update per network."""
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        nets = mlp_networks(self)
        lean = getattr(self, "lean_update", True) and getattr(self, "manual_update", True)
        if nets is not None and lean:  # the same step written out
            for _ in range(gradient_steps):
                self._n_updates += 1
                batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
                manual_ddpg_step(self, nets, batch, self._critic_grad, self._actor_grad)
            return
        pairs = target_pairs(self.policy)
        critic_params = pairs[0][0]
        for _ in range(gradient_steps):
            self._n_updates += 1
            batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            with th.no_grad():
                next_q = th.cat(
                    self.critic_target(batch.next_observations, self.actor_target(batch.next_observations)), dim=1
                )
                target = batch.rewards + (1 - batch.dones) * self.gamma * next_q
            current = th.cat(self.critic(batch.observations, batch.actions), dim=1)
            critic_loss = F.mse_loss(current, target) * self.n_objectives
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            with no_grad_for(critic_params):
                q = th.cat(self.critic(batch.observations, self.actor(batch.observations)), dim=1)
                actor_loss = -self.actor_objective(q).mean()
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
            self.actor.optimizer.step()
            soft_update(pairs, self.tau)

    def actor_objective(self, q: th.Tensor) -> th.Tensor:
        """What the actor maximises, per row of the critic's outputs (:func:`tlo_objective` at this policy's
        threshold)."""
        return tlo_objective(q, self.primary, self.threshold, self.c)

    def _critic_grad(self, q, target):
        """The gradient of ``mse_loss(q, target) * n_objectives`` at ``q``: ``mse_loss_backward`` with the
        product's gradient ``n_objectives``."""
        return (q - target) * (2.0 / q.numel()) * float(self.n_objectives)

    def _actor_grad(self, q):
        """The gradient of ``-mean(clamp(q_p, max=threshold) + c sum_s q_s)`` at ``q``: ``-1 / n`` on the primary
        objective where it is at most the threshold (clamp's backward, the bound included), 0 above it, and
        ``(-1 / n) c`` on every secondary objective, as autograd's mean, add, clamp, mul and index backwards
        give them."""
        base = th.full((q.shape[0],), -1.0 / q.shape[0], dtype=q.dtype, device=q.device)
        g = th.zeros_like(q)
        g[:, self.primary] = th.where(q[:, self.primary] <= self.threshold, base, th.zeros_like(base))
        secondary = [i for i in range(self.n_objectives) if i != self.primary]
        if secondary:
            g[:, secondary] = (base * self.c).unsqueeze(1).expand(-1, len(secondary))
        return g


class CriticActingTLODDPG(CriticActing, TLODDPG):
    """TLO's DDPG acting by its critic's best candidate (``method.acting=critic``, :mod:`gim.morl.critic_acting`),
    the candidates scored by its own actor objective."""

    def acting_values(self, obs, actions):
        return self.actor_objective(th.cat(self.critic(obs, actions), dim=1))


class TLO(Method):
    """TLO on a robot scenario: one vector-critic DDPG policy per threshold, served by ``max w . V``.

    The training blocks cycle through the thresholds (block ``b`` trains
    threshold ``b mod k``, warm-started from that threshold's last policy), so
    every threshold is trained and the whole budget is spent; each block ends
    with ``protocol.eval_episodes`` deterministic episodes of its own that
    measure the policy's value vector.
    """

    name = "tlo"

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        from gim.morl.methods.scalar_agent import ScalarAgent

        super().__init__(cfg, env, seed, library, device)
        sc = cfg.scenario
        self.primary = int(sc.tlo_objective)
        self.thresholds = [float(t) for t in sc.tlo_thresholds] or [0.0]
        self.agent = ScalarAgent(
            cfg,
            self.recorder,
            seed,
            self.device,
            model_cls=CriticActingTLODDPG if acting_of(cfg) == "critic" else TLODDPG,
            n_objectives=self.n_objectives,
            primary=self.primary,
            c=float(cfg.method.c),
        )
        self.members: dict[int, dict[str, Any]] = {}  # threshold index -> {"value", "params"}

    def _primary_weight(self) -> np.ndarray:
        w = np.zeros(self.n_objectives)
        w[self.primary] = 1.0
        return w

    def train_block(self, block: int, episodes: int):
        k = block % len(self.thresholds)
        prev = self.members.get(k)
        self.agent.model.threshold = self.thresholds[k]
        self.agent.start(self._primary_weight(), prev["params"] if prev else None, (self.seed, TRAIN_STREAM, block))
        records, v = self.agent.learn_and_estimate(int(episodes), int(self.cfg.protocol.eval_episodes))
        self.members[k] = {"value": v.tolist(), "params": self.agent.params()}
        return self._primary_weight(), records

    def test_block(self, preference, episodes, block):
        """Serve the threshold policy of largest ``w . V``.  With online test learning it keeps learning by its
        own objective, the thresholded one of its threshold (TLO has no other: the served preference only chose
        the member), and the adapted policy replaces the member (its value: the block's mean vector return)
        when its test returns under ``w`` reach the member's estimate (:func:`gim.morl.methods.base.keeps_adapted`)."""
        w = np.asarray(preference, dtype=np.float64)
        k, m = best_by_value(self.members.items(), w, lambda kv: kv[1]["value"])
        self.agent.model.threshold = self.thresholds[k]
        learning = bool(self.cfg.protocol.test_learning)
        records, kept = serve_and_adapt(
            self.agent, w, m["params"], m["value"], (self.seed, TEST_STREAM, block), episodes, learning
        )
        if kept is not None:
            self.members[k] = {"value": kept.tolist(), "params": self.agent.params()}
        return records

    def save(self, folder: Path) -> None:
        from gim.checkpoint import save_policies

        folder.mkdir(parents=True, exist_ok=True)
        save_policies(folder, {f"t{k}": m["params"] for k, m in self.members.items()})
        (folder / "method.json").write_text(json.dumps({str(k): m["value"] for k, m in self.members.items()}))
        self.agent.save_replay(folder)

    def load(self, folder: Path) -> None:
        from gim.checkpoint import load_policies

        values = json.loads((folder / "method.json").read_text())
        policies = load_policies(folder)
        self.members = {int(k): {"value": v, "params": policies.get(f"t{k}", {})} for k, v in values.items()}
        self.agent.load_replay(folder)

    @classmethod
    def acting_objective(cls, member: CoverageMember, cfg):
        """A member acting by its critic scores the candidates by its threshold's actor objective."""
        if member.threshold is None:
            return None
        primary, threshold, c = int(cfg.scenario.tlo_objective), float(member.threshold), float(cfg.method.c)
        return lambda q: tlo_objective(q, primary, threshold, c)

    def run_metrics(self) -> dict[str, float]:
        return acting_metrics(self.agent.model)

    def coverage_set(self) -> list[CoverageMember]:
        """One member per threshold; acting by the critic, each keeps its critic too (it is the policy)."""
        kept = ("actor.", "critic.qf0.") if isinstance(self.agent.model, CriticActing) else ("actor.",)
        return [
            CoverageMember(
                name=f"tau={self.thresholds[k]:g}",
                params={n: v for n, v in m["params"].items() if n.startswith(kept)},
                region=[self.primary, self.thresholds[k]],
                threshold=self.thresholds[k],
                value=m["value"],
            )
            for k, m in sorted(self.members.items())
        ]

    def close(self) -> None:
        self.agent.close()
