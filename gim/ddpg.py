"""The one place an SB3 DDPG-family model is built from a ``DDPGConfig`` (skills, IM-MORL, OLS, TLO, HDDPG)."""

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


def soft_update(pairs, tau: float) -> None:
    """The target networks' Polyak step, ``target = (1 - tau) target + tau param``, as SB3's
    ``polyak_update`` computes it (a multiply and an add), in two ``_foreach`` calls per network."""
    with th.no_grad():
        for params, targets in pairs:
            th._foreach_mul_(targets, 1 - tau)
            th._foreach_add_(targets, params, alpha=tau)


def target_pairs(policy) -> list:
    """``[(critic params, critic target params), (actor params, actor target params)]``, listed once per policy
    (a policy rebuilt for a new block gets its own lists)."""
    pairs = policy.__dict__.get("_target_pairs")
    if pairs is None:
        pairs = policy.__dict__["_target_pairs"] = [
            (list(policy.critic.parameters()), list(policy.critic_target.parameters())),
            (list(policy.actor.parameters()), list(policy.actor_target.parameters())),
        ]
    return pairs


class frozen:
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
            with frozen(critic_params):
                actor_loss = -self.critic.q1_forward(d.observations, self.actor(d.observations)).mean()
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
            self.actor.optimizer.step()
            soft_update(pairs, tau)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")


def relu_layers(seq: nn.Sequential, last: type | None) -> list[nn.Linear] | None:
    """The ``Linear`` layers of ``Linear, ReLU, ..., Linear[, last]``, or None for any other stack."""
    mods = list(seq)
    if last is not None:
        if not mods or type(mods[-1]) is not last:
            return None
        mods = mods[:-1]
    if not mods or len(mods) % 2 == 0:
        return None
    for i, m in enumerate(mods):
        want = nn.Linear if i % 2 == 0 else nn.ReLU
        if type(m) is not want or (want is nn.ReLU and m.inplace):
            return None
    return mods[0::2]


#: critics whose forward is ``q_networks[0](cat(features, actions))`` (TLO's ``VectorCritic`` splits that output
#: into one column per objective, which changes no number)
WRITTEN_OUT_CRITICS = ("ContinuousCritic", "VectorCritic")


def mlp_networks(model, critics: tuple[str, ...] = WRITTEN_OUT_CRITICS) -> tuple | None:
    """``(actor, actor target, critic, critic target)`` as lists of ``Linear`` layers when the policy is SB3's
    DDPG MLP (a tanh-squashed ``Actor`` and one Q network, of a class named in ``critics``, over a
    ``FlattenExtractor`` of a 1-d Box, ReLU between layers), the shape :func:`manual_ddpg_step` computes; None
    otherwise (cached per policy and ``critics``)."""
    policy = model.policy
    cache = policy.__dict__.setdefault("_mlp_networks", {})
    if critics in cache:
        return cache[critics]
    nets = None
    obs = model.observation_space
    critic = getattr(policy, "critic", None)
    if (
        type(obs) is spaces.Box
        and len(obs.shape) == 1
        and type(policy.actor) is Actor
        and type(policy.actor_target) is Actor
        and type(policy.actor.features_extractor) is FlattenExtractor
        and critic is not None
        and type(critic).__name__ in critics
        and len(critic.q_networks) == 1
        and type(critic.features_extractor) is FlattenExtractor
        and type(policy.critic_target.features_extractor) is FlattenExtractor
        and type(policy.actor_target.features_extractor) is FlattenExtractor
    ):
        layers = (
            relu_layers(policy.actor.mu, nn.Tanh),
            relu_layers(policy.actor_target.mu, nn.Tanh),
            relu_layers(critic.q_networks[0], None),
            relu_layers(policy.critic_target.q_networks[0], None),
        )
        if all(x is not None for x in layers):
            nets = layers
    cache[critics] = nets
    return nets


def _forward(layers: list[nn.Linear], x) -> list:
    """Every layer's output of a ReLU MLP (``F.linear`` is ``addmm(b, x, W^T)`` for a 2-d input; the last layer
    has no ReLU)."""
    outs = []
    for i, lin in enumerate(layers):
        x = th.addmm(lin.bias, x, lin.weight.t())
        if i < len(layers) - 1:
            x = th.relu(x)
        outs.append(x)
    return outs


def _adam(opt, grads: list) -> None:
    """``opt.step()`` with ``grads`` as the parameters' gradients.  For torch's fused Adam it calls the fused
    kernel directly, as ``torch.optim.adam._fused_adam`` does (the steps counted, then ``_fused_adam_``), without
    the per-step grouping, hooks and ``.grad`` writes; any other optimiser, or a fused one before its state
    exists, gets the gradients in ``.grad`` and its own ``step()``."""
    group = opt.param_groups[0]
    plain = not any(group.get(k) for k in ("amsgrad", "maximize", "capturable", "differentiable", "foreach"))
    direct = type(opt) is th.optim.Adam and group.get("fused") and plain and not group.get("decoupled_weight_decay")
    if not (direct and len(opt.param_groups) == 1 and opt.state):
        for p, g in grads:
            p.grad = g
        opt.step()
        return
    params = [p for p, _ in grads]
    states = [opt.state[p] for p in params]
    steps = [s["step"] for s in states]
    th._foreach_add_(steps, 1)
    beta1, beta2 = group["betas"]
    th._fused_adam_(
        params,
        [g for _, g in grads],
        [s["exp_avg"] for s in states],
        [s["exp_avg_sq"] for s in states],
        [],
        steps,
        amsgrad=False,
        lr=group["lr"],
        beta1=beta1,
        beta2=beta2,
        weight_decay=group["weight_decay"],
        eps=group["eps"],
        maximize=False,
        grad_scale=None,
        found_inf=None,
    )


def _backward(layers: list[nn.Linear], x, outs: list, g, weights: bool) -> tuple[list, th.Tensor]:
    """Back through a ReLU MLP from the gradient ``g`` at its output: ``[(param, grad), ...]`` when ``weights``,
    and the gradient at its input ``x``, with the products and reductions autograd's ``AddmmBackward0`` and
    ``threshold_backward`` use (``dW = g^T h``, ``db = g.sum(0)``, ``dh = (g W) * (h > 0)``)."""
    grads = []
    for i in range(len(layers) - 1, -1, -1):
        lin = layers[i]
        if weights:
            grads.append((lin.bias, g.sum(0)))
            grads.append((lin.weight, th.mm(g.t(), outs[i - 1] if i > 0 else x)))
        if i > 0 or not weights:
            g = th.mm(g, lin.weight)
            if i > 0:
                g = th.ops.aten.threshold_backward(g, outs[i - 1], 0)
    return grads, g


def ddpg_critic_grad(q, target):
    """The gradient of ``mse_loss(q, target)`` at ``q``: ``2 (q - y) / n``, as ``mse_loss_backward`` gives it."""
    return (q - target) * (2.0 / q.numel())


def ddpg_actor_grad(q):
    """The gradient of ``-q.mean()`` at ``q``: ``-1 / n`` everywhere, as the mean's backward gives it."""
    return th.full_like(q, -1.0 / q.numel())


def manual_ddpg_step(model, nets: tuple, d, critic_grad=ddpg_critic_grad, actor_grad=ddpg_actor_grad) -> None:
    """One DDPG gradient step (critic, actor, soft update) written out without autograd: the same products,
    element-wise operations and reductions, in the same order, as :class:`LeanUpdate`'s autograd path, so the
    same numbers (``tests/test_speed.py`` compares the parameters bit for bit, fused Adam and not).  The losses
    enter through their gradients at the critic's output: ``critic_grad(q, target)`` (DDPG's MSE by default)
    and ``actor_grad(q)`` (DDPG's ``-mean Q``; TLO passes its thresholded objective's)."""
    actor, actor_target, critic, critic_target = nets
    discounts = d.discounts if d.discounts is not None else model.gamma
    obs = d.observations
    with th.no_grad():
        next_actions = th.tanh(_forward(actor_target, d.next_observations)[-1])
        next_q = _forward(critic_target, th.cat([d.next_observations, next_actions], dim=1))[-1]
        target = d.rewards + (1 - d.dones) * discounts * next_q
        x = th.cat([obs, d.actions], dim=1)
        outs = _forward(critic, x)
        grads, _ = _backward(critic, x, outs, critic_grad(outs[-1], target), weights=True)
        _adam(model.critic.optimizer, grads)
        a_outs = _forward(actor, obs)
        action = th.tanh(a_outs[-1])
        x = th.cat([obs, action], dim=1)
        outs = _forward(critic, x)
        _, g = _backward(critic, x, outs, actor_grad(outs[-1]), weights=False)
        g = th.ops.aten.tanh_backward(g[:, obs.shape[1] :], action)
        grads, _ = _backward(actor, obs, a_outs, g, weights=True)
        _adam(model.actor.optimizer, grads)
        soft_update(target_pairs(model.policy), model.tau)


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


def _optimiser(d, device: str) -> dict:
    """Adam's keyword arguments: fused (one kernel per step, CPU and CUDA) unless ``fused_adam`` is off."""
    return {"optimizer_kwargs": {"fused": True}} if bool(getattr(d, "fused_adam", False)) else {}


def deterministic_actor(model):
    """``obs -> action`` with the model's actor and no noise (a policy served without learning)."""
    import torch

    actor, device = model.actor, model.device

    def act(obs):
        with torch.no_grad():
            return actor(torch.as_tensor(obs, device=device).unsqueeze(0)).cpu().numpy()[0]

    return act


def quiet_logger():
    """An SB3 logger with no outputs (SB3's default creates an empty ``/tmp/SB3-<date>`` folder per learn())."""
    from stable_baselines3.common.logger import Logger

    return Logger(folder=None, output_formats=[])


def resolve_device(compute) -> str:
    """``compute.device`` as a torch device name: ``auto`` is CUDA when torch sees a GPU (UserError for a
    ``cuda`` that is not there)."""
    import torch

    from gim.errors import UserError

    want = getattr(compute.device, "value", compute.device) if compute is not None else "cpu"
    if want == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if want == "cuda" and not torch.cuda.is_available():
        raise UserError("compute.device=cuda but torch sees no GPU (a CPU build of torch?); use compute.device=cpu")
    return str(want)


def configure_torch(compute=None) -> str:
    """One torch thread per worker process, subnormals flushed (``compute.flush_denormal``); returns the device."""
    import torch

    torch.set_num_threads(1)
    if compute is None or bool(compute.flush_denormal):
        torch.set_flush_denormal(True)
    return resolve_device(compute)


def make_ddpg(cls, env, d, seed: int, device: str = "cpu", lean: bool = True, **extra):
    """``cls("MlpPolicy", env, ...)`` with the config's hyper-parameters and Ornstein-Uhlenbeck noise."""
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    n_act = env.action_space.shape[0]
    noise = OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(n_act),
        sigma=float(d.ou_sigma) * np.ones(n_act),
        theta=float(d.ou_theta),
        dt=float(d.ou_dt),
    )
    policy = "MlpPolicy"
    if lean:  # SB3's classes with the lean vector env and the mode-free policy (compute.lean_update)
        if getattr(cls, "vector_env_ok", lambda env: True)(env):  # HDDPG wraps a plain env itself
            env = lean_vec_env(env)
        policy = lean_policy(cls.policy_aliases["MlpPolicy"])
    model = cls(
        policy,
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
        policy_kwargs={"net_arch": list(d.net_arch), **extra.pop("policy_kwargs", {}), **_optimiser(d, device)},
        seed=seed,
        device=device,
        **extra,
    )
    model.set_logger(quiet_logger())
    model.lean_update = bool(lean)
    return model
