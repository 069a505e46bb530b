"""Hierarchical DDPG (paper Algorithm 2): a DDPG whose actions are skills.

The actor outputs one continuous value in [-1, 1], decoded to a skill index
(``n`` equal intervals).  The chosen skill's frozen actor from the skill
library drives the robot for ``skill_steps`` control steps; the transition's
reward is the scalarised reward ``P . r`` summed over those steps with the
per-step discount, and the critic bootstraps with ``gamma ** skill_steps``
(the semi-MDP discount).  Everything else -- critic and actor updates, target
networks, Ornstein-Uhlenbeck exploration on the skill value, callbacks,
``progress_bar=True``, save and load -- is SB3's DDPG unchanged.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3 import DDPG
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from gim.ddpg import ActsFromTheStart, GreedyActing, LeanActing, LeanUpdate, pre_tanh_abs_mean  # noqa: F401  (re-exported)
from gim.envs.wrappers import scalarise
from gim.skills.library import SkillLibrary


def decode_skill(value: float, n_skills: int) -> int:
    """Map an actor output in [-1, 1] to a skill index: ``n`` equal intervals, ends included."""
    v = float(np.clip(value, -1.0, 1.0))
    return min(n_skills - 1, int(np.floor((v + 1.0) / 2.0 * n_skills)))


class SkillExecution(gym.Wrapper):
    """The skill-level (semi-MDP) view of an env: one action = one skill for ``skill_steps`` steps."""

    def __init__(
        self,
        env: gym.Env,
        library: SkillLibrary,
        preference: np.ndarray,
        skill_steps: int,
        gamma: float,
        line: list[int] | None = None,
    ) -> None:
        super().__init__(env)
        library.check_spaces(env.observation_space, env.action_space)
        self.library = library
        #: the skill line: the library indices the n equal intervals of the action decode to, in order
        self.line = list(range(len(library.names))) if line is None else [int(i) for i in line]
        #: how often each library skill was chosen, per phase ("train", "test"); ``phase`` says which counts
        self.phase = "train"
        self.choices = {
            "train": np.zeros(len(library.names), dtype=np.int64),
            "test": np.zeros(len(library.names), dtype=np.int64),
        }
        self.preference = np.asarray(preference, dtype=np.float64)
        self.skill_steps = int(skill_steps)
        self.gamma = float(gamma)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
        self._obs: np.ndarray | None = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def step(self, action):
        skill = self.line[decode_skill(np.asarray(action).reshape(-1)[0], len(self.line))]
        self.choices[self.phase][skill] += 1
        discount = 1.0
        vector = discounted_vector = None
        obs = self._obs
        terminated = truncated = False
        info: dict[str, Any] = {}
        steps = 0
        for _ in range(self.skill_steps):
            obs, r, terminated, truncated, info = self.env.step(self.library.act(skill, obs))
            vector = r if vector is None else vector + r
            d = discount * np.asarray(r, dtype=np.float64)
            discounted_vector = d if discounted_vector is None else discounted_vector + d
            discount *= self.gamma
            steps += 1
            if terminated or truncated:
                break
        self._obs = obs
        # the transition's reward: preference . the skill's discounted vector (what a relabelling buffer recomputes)
        total = scalarise(discounted_vector, self.preference)
        info = dict(
            info, skill=skill, skill_steps=steps, vector_reward=vector, discounted_vector_reward=discounted_vector
        )
        return obs, total, terminated, truncated, info


class HDDPG(LeanUpdate, ActsFromTheStart, LeanActing, DDPG):
    """Algorithm 2: DDPG over the skill library (pass the plain scenario env and the library).

    ``gamma`` is the per-control-step discount; the critic's bootstrap uses
    ``gamma ** skill_steps``.  (At a time-limit truncation SB3 bootstraps with
    the full ``gamma ** skill_steps`` even when fewer steps were left; with
    150-step episodes and 5-step skills that never happens.)  Skills are chosen by
    the actor plus OU noise from the first decision (``ActsFromTheStart``); :class:`SkillCriticHDDPG` may choose
    them by its critic instead (``acting="critic"``).
    """

    @staticmethod
    def vector_env_ok(env) -> bool:
        """Whether ``make_ddpg`` may put ``env`` in a vector env: only once it is a SkillExecution (a plain
        scenario env gets SkillExecution in ``__init__``, inside SB3's own vector env)."""
        return isinstance(env, SkillExecution)

    def __init__(
        self,
        policy: Any,
        env: Any,
        skill_library: SkillLibrary | None = None,
        preference: np.ndarray | None = None,
        skill_steps: int = 5,
        gamma: float = 0.99,
        **kwargs: Any,
    ) -> None:
        self.skill_steps = int(skill_steps)
        self.step_gamma = float(gamma)
        if skill_library is not None and not isinstance(env, SkillExecution):
            n = env.unwrapped.reward_space.shape[0]
            pref = np.full(n, 1.0 / n) if preference is None else preference
            env = SkillExecution(env, skill_library, pref, self.skill_steps, self.step_gamma)
        if kwargs.get("_init_setup_model") is False:  # SB3's load(): gamma comes from the saved data
            super().__init__(policy, env, **kwargs)
        else:
            super().__init__(policy, env, gamma=self.step_gamma**self.skill_steps, **kwargs)


def skill_centre(index, n_skills: int):
    """The centre of interval ``index`` of a line of ``n_skills`` equal intervals of [-1, 1] (a torch tensor)."""
    return -1.0 + (2.0 * index.float() + 1.0) / n_skills


def skill_index(actions, n_skills: int):
    """:func:`decode_skill` on a batch of actions (a torch tensor of shape (batch, 1)): the bins' indices."""
    import torch as th

    v = th.clamp(actions, -1.0, 1.0)
    return th.clamp(th.floor((v + 1.0) / 2.0 * n_skills), max=n_skills - 1).long()


class SkillCritic(ContinuousCritic):
    """``Q(s, .)`` over the skills of the line: one network, one output per skill.  ``forward(obs, actions)``
    returns the output of the skill each action decodes to (SB3's critic interface); :meth:`q_all` all of
    them, for the paper's TD target ``r + gamma max_eta' Q(s', eta')``."""

    def __init__(self, *args, n_skills: int = 10, **kwargs) -> None:
        kwargs["n_critics"] = 1
        super().__init__(*args, **kwargs)
        self.n_skills = int(n_skills)
        activation = kwargs.get("activation_fn", nn.ReLU)
        net = nn.Sequential(*create_mlp(kwargs["features_dim"], self.n_skills, kwargs["net_arch"], activation))
        self.qf0 = net
        self.q_networks = [net]

    def q_all(self, obs):
        import torch as th

        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        return self.qf0(features)

    def forward(self, obs, actions):
        return (self.q_all(obs).gather(1, skill_index(actions, self.n_skills)),)


class SkillPolicy(TD3Policy):
    """SB3's TD3 policy with the :class:`SkillCritic`."""

    def __init__(self, *args, n_skills: int = 10, **kwargs) -> None:
        self.n_skills = int(n_skills)
        super().__init__(*args, **kwargs)

    def make_critic(self, features_extractor=None) -> SkillCritic:
        kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return SkillCritic(**kwargs, n_skills=self.n_skills).to(self.device)


class SkillCriticHDDPG(GreedyActing, HDDPG):
    """HDDPG with a critic over the skills (``method.critic=skills``): the project's reading of the paper's TD
    error, ``delta = r + gamma max_eta' Q(s', eta') - Q(s, eta)``, a max over the skills.

    The critic learns ``Q(s, eta)`` for the skill ``eta`` the noisy action decoded to, with that max in its
    target; the actor learns to pick the critic's best skill (a regression of ``mu(s)`` onto the centre of the
    best skill's interval of the line), so its tanh output stays inside the line and never saturates.  With
    ``acting="actor"`` (the class's default; Algorithm 2) acting is HDDPG's: ``mu(s)`` plus OU noise, decoded.
    Everything else (replay, targets' soft update, the semi-MDP discount) is HDDPG's.

    ``acting="critic"`` (``method.acting=critic``, the project's config default) acts by the critic instead: the
    centre of the critic's best skill's interval plus the same OU noise, decoded, in training and in testing
    (:meth:`greedy_actions`; :func:`gim.ddpg.deterministic_actor` and SB3's :meth:`predict` without noise).  The
    actor still learns its regression (its pre-tanh metric and :meth:`actor_follows_critic` stay measurable) but
    chooses nothing.
    """

    policy_aliases = {"MlpPolicy": SkillPolicy}
    acting = "actor"

    def __init__(self, policy, env, *args, acting: str = "actor", **kwargs) -> None:
        if acting not in ("actor", "critic"):
            raise ValueError(f"acting must be 'actor' or 'critic' (got {acting!r})")
        self.acting = acting
        if kwargs.get("skill_library") is not None:
            n = len(kwargs["skill_library"].names)
        elif hasattr(env, "get_attr"):  # a vector env around a SkillExecution
            n = len(env.get_attr("line")[0])
        else:
            n = len(env.get_wrapper_attr("line"))
        kwargs["policy_kwargs"] = dict(kwargs.get("policy_kwargs") or {}, n_skills=n)
        super().__init__(policy, env, *args, **kwargs)

    def greedy_actions(self, obs):
        """The centre of the critic's best skill's interval of the line, per observation (a tensor batch)."""
        import torch as th

        with th.no_grad():
            return skill_centre(self.critic.q_all(obs).argmax(dim=1, keepdim=True), self.critic.n_skills)

    def actor_follows_critic(self, observations: np.ndarray) -> float:
        """The share of ``observations`` at which the actor's output decodes to the critic's best skill (nan for
        none): 1 when the actor has learned its regression, 1 / n by chance."""
        import torch as th

        if len(observations) == 0:
            return float("nan")
        n = self.critic.n_skills
        with th.no_grad():
            obs = th.as_tensor(np.asarray(observations), device=self.device)
            best = self.critic.q_all(obs).argmax(dim=1, keepdim=True)
            return float((skill_index(self.actor(obs), n) == best).float().mean())

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        import torch as th
        import torch.nn.functional as F

        from gim.ddpg_step import mlp_networks, soft_update, target_pairs

        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        nets = mlp_networks(self, critics=("SkillCritic",))
        if nets is not None and getattr(self, "lean_update", True) and getattr(self, "manual_update", True):
            for _ in range(gradient_steps):
                self._n_updates += 1
                skill_critic_step(self, nets, self.replay_buffer.sample(batch_size, env=self._vec_normalize_env))
            return
        pairs = target_pairs(self.policy)
        n = self.critic.n_skills
        for _ in range(gradient_steps):
            self._n_updates += 1
            d = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            discounts = d.discounts if d.discounts is not None else self.gamma
            with th.no_grad():
                next_q = self.critic_target.q_all(d.next_observations).max(dim=1, keepdim=True).values
                target = d.rewards + (1 - d.dones) * discounts * next_q
            q = self.critic.q_all(d.observations)
            critic_loss = F.mse_loss(q.gather(1, skill_index(d.actions, n)), target)
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            with th.no_grad():
                best = self.critic.q_all(d.observations).argmax(dim=1, keepdim=True).float()
                centre = -1.0 + (2.0 * best + 1.0) / n
            actor_loss = F.mse_loss(self.actor(d.observations), centre)
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()
            soft_update(pairs, self.tau)


def skill_critic_step(model, nets: tuple, d) -> None:
    """:class:`SkillCriticHDDPG`'s gradient step written out without autograd, as :func:`gim.ddpg_step.manual_ddpg_step`
    is for DDPG: the critic's MSE on the chosen skill's output (gather's backward: the gradient scattered into
    zeros), then the actor's MSE towards the centre of the updated critic's best skill, the same products and
    element-wise operations as the autograd path, so the same numbers (``tests/test_speed.py``)."""
    import torch as th

    from gim.ddpg_step import _adam, _backward, _forward, soft_update, target_pairs

    actor, _, critic, critic_target = nets
    n = model.critic.n_skills
    obs = d.observations
    discounts = d.discounts if d.discounts is not None else model.gamma
    with th.no_grad():
        next_q = _forward(critic_target, d.next_observations)[-1].max(dim=1, keepdim=True).values
        target = d.rewards + (1 - d.dones) * discounts * next_q
        outs = _forward(critic, obs)
        index = skill_index(d.actions, n)
        chosen = outs[-1].gather(1, index)
        g = th.zeros_like(outs[-1]).scatter_add_(1, index, (chosen - target) * (2.0 / chosen.numel()))
        grads, _ = _backward(critic, obs, outs, g, weights=True)
        _adam(model.critic.optimizer, grads)
        best = _forward(critic, obs)[-1].argmax(dim=1, keepdim=True).float()
        centre = -1.0 + (2.0 * best + 1.0) / n
        a_outs = _forward(actor, obs)
        action = th.tanh(a_outs[-1])
        g = th.ops.aten.tanh_backward((action - centre) * (2.0 / action.numel()), action)
        grads, _ = _backward(actor, obs, a_outs, g, weights=True)
        _adam(model.actor.optimizer, grads)
        soft_update(target_pairs(model.policy), model.tau)
