"""The one place an SB3 DDPG-family model is built from a ``DDPGConfig`` (skills, IM-MORL, OLS, TLO, HDDPG), and
the lean path around SB3 it runs on: a fork of SB3 2.9's ``TD3.train``, ``_sample_action``,
``DummyVecEnv.step_wait`` and ``set_training_mode`` (``pyproject.toml`` bounds SB3 to the versions its
bit-identity tests pass on), with the update written out in :mod:`gim.ddpg_step`."""

from __future__ import annotations

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import DDPG
from stable_baselines3.common.callbacks import StopTrainingOnMaxEpisodes
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.common.type_aliases import TrainFrequencyUnit
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.td3.policies import Actor
from torch import nn
from torch.nn import functional as F

# the written-out step (LeanUpdate looks manual_ddpg_step up here, where a test can wrap it)
from gim.ddpg_step import manual_ddpg_step, mlp_networks, soft_update, target_pairs
from gim.device import configure_torch, resolve_device  # noqa: F401  (part of this module's interface)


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


class no_grad_for:
    """Inside, ``params`` take no gradients (the critic's weights in the actor's backward pass)."""

    def __init__(self, params) -> None:
        self.params = params

    def __enter__(self):
        for p in self.params:
            p.requires_grad_(False)

    def __exit__(self, *exc):
        for p in self.params:
            p.requires_grad_(True)


class LeanUpdate:
    """Mixin: SB3's TD3/DDPG ``train()`` with the same arithmetic and less work around it.

    For DDPG (no target smoothing: TD3's noise clipped to [0, 0]; an actor
    update every step) it skips what has no effect there: the target-policy
    noise (a tensor of normals clamped to 0), the per-step ``loss.item()`` synchronisations (the
    losses were only logged) and the Python loop of the target networks'
    soft update (``_foreach_mul_`` and ``_foreach_add_``: the same two
    operations, so the same numbers), and the critic's weight gradients in
    the actor's backward pass (SB3 computes them and the next critic step's
    ``zero_grad()`` discards them).  Any other TD3 setting runs SB3's own
    ``train()``.  ``tests/test_speed.py`` checks that the parameters after a
    seeded run are bit-identical to SB3's.  (SB3's noise draw also advances
    torch's global generator; nothing here draws from it between the
    re-seedings at every block and cycle, so skipping the draw changes no
    number.  A future torch draw there would need the draw back.)

    For SB3's DDPG MLP (:func:`mlp_networks`) the step is written out without
    autograd (:func:`manual_ddpg_step`: the same products and element-wise
    operations, fused Adam's kernel called directly), about 1.3x faster than
    the autograd path (``gim bench update``) and bit-identical to it; a model
    with ``manual_update = False`` keeps the autograd path.  Mirrors SB3
    2.9's ``TD3.train`` and torch 2.13's ``_fused_adam``.
    """

    def _lean(self) -> bool:
        return (
            getattr(self, "lean_update", True)
            and self.policy_delay == 1
            and self.target_noise_clip == 0  # DDPG: TD3's target noise clipped to [0, 0]
            and not self.critic_batch_norm_stats
            and not self.actor_batch_norm_stats
        )

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        if not self._lean():
            if getattr(self, "pre_tanh_penalty", 0.0) > 0:
                from gim.errors import UserError

                raise UserError("ddpg.pre_tanh_penalty needs the lean update (compute.lean_update=true)")
            return super().train(gradient_steps, batch_size)
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        nets = mlp_networks(self)
        if nets is not None and getattr(self, "manual_update", True):
            for _ in range(gradient_steps):
                self._n_updates += 1
                d = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
                manual_ddpg_step(self, nets, d)
            self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
            return
        pairs = target_pairs(self.policy)
        tau = self.tau
        critic_params = pairs[0][0]
        squashed = type(self.actor_target) is Actor and type(self.actor_target.mu[-1]) is nn.Tanh
        for _ in range(gradient_steps):
            self._n_updates += 1
            d = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            discounts = d.discounts if d.discounts is not None else self.gamma
            with th.no_grad():
                next_actions = self.actor_target(d.next_observations)
                if not squashed:  # a tanh output lies in [-1, 1] already
                    next_actions = next_actions.clamp(-1, 1)
                next_q = self.critic_target(d.next_observations, next_actions)
                if len(next_q) == 1:  # DDPG's one critic: TD3's min over critics is the critic itself
                    next_q = next_q[0]
                else:
                    next_q, _ = th.min(th.cat(next_q, dim=1), dim=1, keepdim=True)
                target = d.rewards + (1 - d.dones) * discounts * next_q
            current = self.critic(d.observations, d.actions)
            critic_loss = F.mse_loss(current[0], target)  # SB3's sum over critics: 0 + the loss
            for q in current[1:]:
                critic_loss = critic_loss + F.mse_loss(q, target)
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            # the actor's loss needs the critic's gradient with respect to the action only: its weights' gradients
            # would be thrown away by the next critic step's zero_grad(), so they are not computed
            with no_grad_for(critic_params):
                penalty = getattr(self, "pre_tanh_penalty", 0.0)
                if penalty > 0 and squashed:  # the actor's loss plus penalty * mean(pre-tanh ** 2)
                    pre = self.actor.mu[:-1](self.actor.extract_features(d.observations, self.actor.features_extractor))
                    actor_loss = -self.critic.q1_forward(d.observations, th.tanh(pre)).mean()
                    actor_loss = actor_loss + penalty * pre.pow(2).mean()
                else:
                    actor_loss = -self.critic.q1_forward(d.observations, self.actor(d.observations)).mean()
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
            self.actor.optimizer.step()
            soft_update(pairs, tau)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")


class LeanActing:
    """Mixin: SB3's ``_sample_action`` (policy action, scaled, OU noise added, clipped) without the work around
    ``predict()`` that has no effect here.

    Per control step SB3's ``predict()`` walks every module to set eval mode (a no-op after the first step
    past an update: these MLPs have no dropout or batch norm, so the mode changes no number), checks for a
    Gym/VecEnv mix-up, copies the observation and finds the policy's device by walking its parameters.  This
    path sets eval mode only when the policy is in training mode, uses the model's device, and otherwise runs
    the same operations in the same order and dtypes: ``np.array`` + reshape, the actor (SB3's ``Actor``
    over a ``FlattenExtractor``: ``mu(flatten(obs.float()))``, what ``Actor.forward`` computes) under
    ``no_grad``, ``unscale_action`` (tanh-squashed policies) or the clip, ``scale_action``, the noise and the
    clip to [-1, 1] (``np.minimum(np.maximum(...))``: the same values as ``np.clip``, NaN included),
    ``unscale_action``, each written out as SB3 writes it.  ``tests/test_speed.py`` checks that a seeded
    run's actions and parameters are bit-identical to SB3's.  Off (``compute.lean_update=false``), in the
    warm-up of uniform actions, for gSDE and for non-Box spaces it is SB3's own code.
    """

    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        if (
            not getattr(self, "lean_update", True)
            or self.num_timesteps < learning_starts
            or self.use_sde
            or not isinstance(self.action_space, spaces.Box)
            or type(self.observation_space) is not spaces.Box
            or len(self.observation_space.shape) != 1
        ):
            return super()._sample_action(learning_starts, action_noise, n_envs)
        policy = self.policy
        if policy.training:
            policy.set_training_mode(False)
        obs = np.array(self._last_obs).reshape((-1, *self.observation_space.shape))
        actor = policy.actor
        with th.no_grad():
            obs_t = th.as_tensor(obs, device=self.device)
            if type(actor) is Actor and type(actor.features_extractor) is FlattenExtractor:
                actions = mlp_forward(actor.mu, actor.features_extractor.flatten(obs_t.float()))
            else:
                actions = policy._predict(obs_t, deterministic=False)
        actions = actions.cpu().numpy().reshape((-1, *self.action_space.shape))
        low, high = policy.action_space.low, policy.action_space.high
        if policy.squash_output:
            actions = low + (0.5 * (actions + 1.0) * (high - low))
        else:
            actions = np.clip(actions, low, high)
        scaled_action = 2.0 * ((actions - low) / (high - low)) - 1.0
        if action_noise is not None:
            scaled_action = np.minimum(np.maximum(scaled_action + action_noise(), -1), 1)
        return low + (0.5 * (scaled_action + 1.0) * (high - low)), scaled_action


def pre_tanh_abs_mean(model, observations: np.ndarray) -> float:
    """The mean |pre-tanh output| of a DDPG actor (``mu`` without its last ``Tanh``) over ``observations``: near
    0 the actor's gradient flows, above about 3 the tanh is saturated and the actor stops learning."""
    import torch

    mu = model.actor.mu
    with torch.no_grad():
        x = torch.as_tensor(observations, dtype=torch.float32, device=model.device).reshape(len(observations), -1)
        return float(mu[:-1](x).abs().mean()) if len(observations) else float("nan")


def mlp_forward(seq: nn.Sequential, x):
    """``seq(x)`` for a Sequential of ``Linear``, ``ReLU`` and ``Tanh`` layers, as their ``forward`` methods
    compute it (``F.linear``, ``F.relu``, ``torch.tanh``) without the per-module call machinery (hooks are
    not used here); any other layer is called as it is."""
    for m in seq:
        t = type(m)
        if t is nn.Linear:
            x = F.linear(x, m.weight, m.bias)
        elif t is nn.ReLU and not m.inplace:
            x = F.relu(x)
        elif t is nn.Tanh:
            x = th.tanh(x)
        else:
            x = m(x)
    return x


class LeanVecEnv(DummyVecEnv):
    """SB3's ``DummyVecEnv`` without the per-step ``deepcopy`` of the info dicts.

    The envs build a new info dict at every step (``RobotEnv._info``, the wrappers' ``dict(info, ...)``) and
    SB3 reads a step's infos at once (the replay buffer copies what it keeps), so a new list of the same dicts
    carries the same data.  Everything else is ``DummyVecEnv.step_wait`` line for line.
    """

    def step_wait(self):
        for i in range(self.num_envs):
            obs, self.buf_rews[i], terminated, truncated, info = self.envs[i].step(self.actions[i])
            self.buf_dones[i] = terminated or truncated
            info["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[i]:
                info["terminal_observation"] = obs
                obs, self.reset_infos[i] = self.envs[i].reset()
            self.buf_infos[i] = info
            self._save_obs(i, obs)
        return self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones), list(self.buf_infos)


def lean_vec_env(env):
    """``env`` as SB3's ``_wrap_env`` wraps a 1-d Box env (a ``Monitor``, then one env in a vector env), with a
    :class:`LeanVecEnv`; a vector env or any other space is returned as it is (SB3 wraps it)."""
    from stable_baselines3.common.env_util import is_wrapped
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import VecEnv

    if (
        isinstance(env, VecEnv)
        or type(env.observation_space) is not spaces.Box
        or len(env.observation_space.shape) != 1
    ):
        return env
    monitored = env if is_wrapped(env, Monitor) else Monitor(env)
    return LeanVecEnv([lambda: monitored])


#: modules whose forward does not read ``training`` (leaves); containers are taken as they are
MODE_FREE_LEAVES = (nn.Linear, nn.Flatten, nn.Identity, nn.ReLU, nn.Tanh, nn.LeakyReLU, nn.ELU, nn.SiLU, nn.Sigmoid)


def mode_free(module: nn.Module) -> bool:
    """True when no leaf module's computation depends on train/eval mode (no dropout, no batch norm)."""
    return all(type(m) in MODE_FREE_LEAVES for m in module.modules() if next(m.children(), None) is None)


class ModeFree:
    """Policy mixin: ``set_training_mode`` records the flag without walking the modules when the policy is
    :func:`mode_free` (SB3 walks every module twice per update: into training mode for ``train()``, back to
    eval mode for the next rollout, and neither changes a number for an MLP).  Only the policy's own
    ``training`` flag follows; its actor and critic keep the flags they were built with."""

    def set_training_mode(self, mode: bool) -> None:
        free = self.__dict__.get("_mode_free")
        if free is None:
            free = self.__dict__["_mode_free"] = mode_free(self)
        if free:
            self.training = mode
        else:
            super().set_training_mode(mode)


_LEAN_POLICIES: dict[type, type] = {}


def lean_policy(base: type) -> type:
    """``base`` with :class:`ModeFree` (one class per base, so policies rebuilt per block keep it)."""
    if base not in _LEAN_POLICIES:
        name = f"ModeFree{base.__name__}"
        cls = _LEAN_POLICIES[base] = type(name, (ModeFree, base), {"__module__": __name__, "__qualname__": name})
        globals()[name] = cls  # found by name, as pickle looks a class up
    return _LEAN_POLICIES[base]


class SkillDDPG(LeanUpdate, LeanActing, DDPG):
    """Phase 1's DDPG per skill: SB3's, with the lean update and lean acting."""


class PolicyDDPG(LeanUpdate, ActsFromTheStart, LeanActing, DDPG):
    """SB3's DDPG acting with its policy from the first step (IM-MORL, OLS), with the lean update and acting."""


class StopAfterEpisodes(StopTrainingOnMaxEpisodes):
    """SB3's ``StopTrainingOnMaxEpisodes`` without losing the block's last transition.

    SB3's ``collect_rollouts`` returns as soon as a callback says stop, before it stores the step in the replay
    buffer and before the gradient step that follows it, so the last transition of every block (on TS the only
    one that carries a treasure) would never be learned from.  Here the stopping step is stored and trained on
    as SB3 would have done had it gone on: ``_update_info_buffer`` and ``_store_transition`` with the step's
    own locals, then the rollout's gradient steps when the step completes a rollout of ``train_freq`` steps
    past ``learning_starts``.  So the buffer holds every control step played (decisions, for HDDPG).
    """

    def _on_step(self) -> bool:
        go_on = super()._on_step()
        if not go_on:
            m, loc = self.model, self.locals
            m._update_info_buffer(loc["infos"], loc["dones"])
            m._store_transition(
                loc["replay_buffer"], loc["buffer_actions"], loc["new_obs"], loc["rewards"], loc["dones"], loc["infos"]
            )
            freq, steps = m.train_freq, int(loc["num_collected_steps"])
            if freq.unit == TrainFrequencyUnit.STEP and steps == freq.frequency and m.num_timesteps > m.learning_starts:
                gradient_steps = m.gradient_steps if m.gradient_steps >= 0 else steps
                if gradient_steps > 0:
                    m.train(batch_size=m.batch_size, gradient_steps=gradient_steps)
        return go_on


def learn_episodes(model, episodes: int) -> None:
    """``model.learn`` for exactly ``episodes`` episodes, every transition stored (:class:`StopAfterEpisodes`)."""
    model.learn(total_timesteps=10**9, callback=StopAfterEpisodes(int(episodes)), reset_num_timesteps=True)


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


def _optimiser(ddpg, device: str) -> dict:
    """Adam's keyword arguments: fused (one kernel per step, CPU and CUDA) unless ``fused_adam`` is off."""
    return {"optimizer_kwargs": {"fused": True}} if bool(getattr(ddpg, "fused_adam", False)) else {}


class GreedyActing:
    """Mixin: with ``acting == "critic"`` the model acts by its ``greedy_actions(obs)`` (the critic's choice: HDDPG's
    best skill, :class:`gim.morl.hddpg.SkillCriticHDDPG`; an atomic learner's best candidate,
    :class:`gim.morl.critic_acting.CriticActing`) from the first step, plus the exploration noise, clipped as SB3
    clips; SB3's ``predict`` serves it without noise (SB3's DDPG adds none there either).  Otherwise the model's own
    acting.  For a ``[-1, 1]`` action box (the scaled and the env's actions are the same)."""

    acting = "actor"

    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        if self.acting != "critic":
            return super()._sample_action(learning_starts, action_noise, n_envs)
        obs = np.array(self._last_obs).reshape((-1, *self.observation_space.shape))
        actions = self.greedy_actions(th.as_tensor(obs, device=self.device)).cpu().numpy()
        actions = actions.reshape((-1, *self.action_space.shape))
        if action_noise is not None:
            actions = np.minimum(np.maximum(actions + action_noise(), -1), 1)
        return actions, actions

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        if self.acting != "critic":
            return super().predict(observation, state, episode_start, deterministic)
        obs = np.asarray(observation, dtype=np.float32)
        batch = obs.reshape((-1, *self.observation_space.shape))
        actions = self.greedy_actions(th.as_tensor(batch, device=self.device)).cpu().numpy()
        return (actions if obs.ndim > len(self.observation_space.shape) else actions[0]), state


def deterministic_actor(model):
    """``obs -> action`` with the model's actor and no noise (a policy served without learning); a model that acts
    by its critic (HDDPG with ``acting="critic"``) serves its critic's best skill."""
    import torch

    if getattr(model, "acting", "actor") == "critic":
        device = model.device

        def greedy(obs):
            return model.greedy_actions(torch.as_tensor(obs, device=device).unsqueeze(0)).cpu().numpy()[0]

        return greedy
    actor, device = model.actor, model.device

    def act(obs):
        with torch.no_grad():
            return actor(torch.as_tensor(obs, device=device).unsqueeze(0)).cpu().numpy()[0]

    return act


def quiet_logger():
    """An SB3 logger with no outputs (SB3's default creates an empty ``/tmp/SB3-<date>`` folder per learn())."""
    from stable_baselines3.common.logger import Logger

    return Logger(folder=None, output_formats=[])


def make_ddpg(cls, env, ddpg, seed: int, device: str = "cpu", lean: bool = True, **extra):
    """``cls("MlpPolicy", env, ...)`` with the config's hyper-parameters and Ornstein-Uhlenbeck noise."""
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    n_act = env.action_space.shape[0]
    noise = OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(n_act),
        sigma=float(ddpg.ou_sigma) * np.ones(n_act),
        theta=float(ddpg.ou_theta),
        dt=float(ddpg.ou_dt),
    )
    policy = "MlpPolicy"
    if lean:  # SB3's classes with the lean vector env and the mode-free policy (compute.lean_update)
        if getattr(cls, "vector_env_ok", lambda env: True)(env):  # HDDPG wraps a plain env itself
            env = lean_vec_env(env)
        policy = lean_policy(cls.policy_aliases["MlpPolicy"])
    model = cls(
        policy,
        env,
        learning_rate=float(ddpg.learning_rate),
        buffer_size=int(ddpg.buffer_size),
        learning_starts=int(ddpg.learning_starts),
        batch_size=int(ddpg.batch_size),
        tau=float(ddpg.tau),
        gamma=float(ddpg.gamma),
        train_freq=int(ddpg.train_freq),
        gradient_steps=int(ddpg.gradient_steps),
        action_noise=noise,
        policy_kwargs={"net_arch": list(ddpg.net_arch), **extra.pop("policy_kwargs", {}), **_optimiser(ddpg, device)},
        seed=seed,
        device=device,
        **extra,
    )
    model.set_logger(quiet_logger())
    model.lean_update = bool(lean)
    model.pre_tanh_penalty = float(getattr(ddpg, "pre_tanh_penalty", 0.0))
    return model
