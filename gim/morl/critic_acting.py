"""Acting by the critic over continuous actions: ``method.acting=critic`` for IM-MORL, OLS and TLO.

The counterpart, for the learners over the four wheel controls, of GIM-MORL's HDDPG acting by its critic's best
skill (:class:`gim.morl.hddpg.SkillCriticHDDPG`, ``method.acting=critic``, the project's default for GIM-MORL
since ``cf0140d``).  A continuous critic has no exact best action, so the policy is the critic's best of a fixed
set of candidates: the actor's own action ``mu(s)`` and the ``3^d`` points of the grid ``{-1, 0, 1}^d`` of the
action box (81 for the robot's four wheel controls), scored by what the actor maximises (DDPG: ``Q(s, a)``; TLO:
its thresholded objective, :meth:`gim.morl.methods.tlo.TLODDPG.actor_objective`).  The same OU noise is added and
the sum clipped to the box, as SB3 clips, in training and in testing; served without learning it is the best
candidate itself (:func:`gim.ddpg.deterministic_actor`, SB3's :meth:`predict`).  The candidates are fixed:
acting by the critic draws no random stream of its own (the OU noise is the learner's, as by the actor).
Everything else (the critic's and the actor's updates, the replay) is the learner's own: the actor still learns
to maximise its critic, but chooses nothing.

``acting="actor"`` (the default: the paper's DDPG) leaves the learners untouched: they build their own classes
(:class:`gim.ddpg.PolicyDDPG`, :class:`gim.morl.methods.tlo.TLODDPG`), and :class:`CriticActingDDPG` and
``CriticActingTLODDPG`` only under ``acting="critic"``.  The probe that measured how far the actors are from
their critics' best is ``docs/data/atomic_actor_probe.py`` (docs/results.md).
"""

from __future__ import annotations

import itertools

import numpy as np

from gim.ddpg import GreedyActing, PolicyDDPG

ACTINGS = ("actor", "critic")


def action_grid(dim: int):
    """The ``3^dim`` points of ``{-1, 0, 1}^dim`` (a float32 tensor, rows in ``itertools.product`` order)."""
    import torch as th

    return th.tensor(list(itertools.product((-1.0, 0.0, 1.0), repeat=int(dim))), dtype=th.float32)


def best_candidates(obs, actor_actions, grid, values):
    """Per row of ``obs`` (a ``batch x features`` tensor), the best by ``values`` (``(obs, actions) -> batch``
    scores) of its actor's action (``actor_actions``, ``batch x dim``) and every row of ``grid`` (``k x dim``); the
    actor's action wins a tie, then the grid's first."""
    import torch as th

    n, k = obs.shape[0], grid.shape[0]
    candidates = th.cat([actor_actions.unsqueeze(1), grid.to(obs.device).expand(n, k, -1)], dim=1)  # n x (1+k) x d
    flat_obs = obs.unsqueeze(1).expand(n, k + 1, obs.shape[1]).reshape(n * (k + 1), obs.shape[1])
    scores = values(flat_obs, candidates.reshape(n * (k + 1), -1)).reshape(n, k + 1)
    best = scores.argmax(dim=1)  # the first maximum: the actor's action on a tie
    return candidates[th.arange(n, device=obs.device), best]


class CriticActing(GreedyActing):
    """Mixin for an SB3 DDPG over a ``[-1, 1]`` action box (before the learner's class in the bases): with
    ``acting="critic"`` it acts by its critic's best candidate (the module's docstring), else as the learner."""

    acting = "actor"

    def __init__(self, *args, acting: str = "actor", **kwargs) -> None:
        if acting not in ACTINGS:
            raise ValueError(f"acting must be 'actor' or 'critic' (got {acting!r})")
        self.acting = acting
        super().__init__(*args, **kwargs)
        low, high = self.action_space.low, self.action_space.high
        if not (np.all(low == -1.0) and np.all(high == 1.0)):
            raise ValueError("acting by the critic needs the action box [-1, 1]^d (the robot's wheel controls)")
        self._grid = action_grid(self.action_space.shape[0])

    def acting_values(self, obs, actions):
        """What the actor maximises, per row: the critic's ``Q(s, a)`` (TLO overrides it with its objective)."""
        import torch as th

        return th.cat(self.critic(obs, actions), dim=1)[:, 0]

    def greedy_actions(self, obs):
        """The critic's best candidate per observation (a tensor batch)."""
        import torch as th

        with th.no_grad():
            return best_candidates(obs, self.actor(obs), self._grid, self.acting_values)

    def actor_beaten(self, observations: np.ndarray) -> float:
        """The share of ``observations`` at which some grid point has a higher acting value than the actor's own
        action (nan for none): 0 for an actor that maximises its critic (``docs/data/atomic_actor_probe.py``'s
        ``beaten``)."""
        import torch as th

        if len(observations) == 0:
            return float("nan")
        with th.no_grad():
            obs = th.as_tensor(np.asarray(observations), device=self.device)
            n, k = obs.shape[0], self._grid.shape[0]
            grid = self._grid.to(obs.device)
            flat_obs = obs.unsqueeze(1).expand(n, k, obs.shape[1]).reshape(n * k, obs.shape[1])
            on_grid = self.acting_values(flat_obs, grid.repeat(n, 1)).reshape(n, k)
            own = self.acting_values(obs, self.actor(obs))
            return float((on_grid.max(dim=1).values > own).float().mean())


def acting_metrics(model) -> dict[str, float]:
    """A finished run's metric of a learner acting by its critic: ``atomic_actor_beaten``, the share of its last
    replay buffer's states (2,000 evenly spaced) at which a grid point beats its actor's action (none for a
    learner acting by its actor: its records stay as they were)."""
    from gim.morl.replay import replay_states

    if not isinstance(model, CriticActing) or model.acting != "critic":
        return {}
    return {"atomic_actor_beaten": model.actor_beaten(replay_states(model.replay_buffer))}


def acting_of(cfg) -> str:
    """The run's ``method.acting`` (``actor`` where the method has none)."""
    acting = cfg.method.get("acting", "actor")
    return str(getattr(acting, "value", acting))


class CriticActingDDPG(CriticActing, PolicyDDPG):
    """IM-MORL's and OLS's DDPG (:class:`gim.ddpg.PolicyDDPG`) acting by its critic's best candidate."""
