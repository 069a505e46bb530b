"""One DDPG gradient step written out without autograd: the critic step, the actor step, fused Adam and the
soft update as the matrix products and element-wise kernels autograd would run, in the same order, so the same
numbers (``tests/test_speed.py``).  Mirrors SB3 2.9's ``TD3.train`` for DDPG and torch 2.13's ``_fused_adam``;
:class:`gim.ddpg.LeanUpdate` takes it for SB3's DDPG MLP, TLO's vector critic and HDDPG's critic over the skills
build on its pieces."""

from __future__ import annotations

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.td3.policies import Actor
from torch import nn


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


def pre_tanh_penalty_grad(pre, penalty: float):
    """The gradient of ``penalty * mean(pre ** 2)`` at the actor's pre-tanh output ``pre``: ``2 penalty pre / n``
    (``pre ** 2``'s backward, ``2 pre``, times the mean's ``1 / n`` and the factor)."""
    return pre * (2.0 * penalty / pre.numel())


def manual_ddpg_step(model, nets: tuple, d, critic_grad=ddpg_critic_grad, actor_grad=ddpg_actor_grad) -> None:
    """One DDPG gradient step (critic, actor, soft update) written out without autograd: the same products,
    element-wise operations and reductions, in the same order, as :class:`LeanUpdate`'s autograd path, so the
    same numbers (``tests/test_speed.py`` compares the parameters bit for bit, fused Adam and not).  The losses
    enter through their gradients at the critic's output: ``critic_grad(q, target)`` (DDPG's MSE by default)
    and ``actor_grad(q)`` (DDPG's ``-mean Q``; TLO passes its thresholded objective's).  A model whose
    ``pre_tanh_penalty`` is above 0 adds that factor times the mean squared pre-tanh output to the actor's loss
    (``ddpg.pre_tanh_penalty``: it keeps the tanh out of saturation, where its gradient vanishes); the autograd
    path then gives the same step within float32 rounding, not bit for bit (it sums the two branches itself)."""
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
        penalty = getattr(model, "pre_tanh_penalty", 0.0)
        if penalty > 0:
            g = g + pre_tanh_penalty_grad(a_outs[-1], penalty)
        grads, _ = _backward(actor, obs, a_outs, g, weights=True)
        _adam(model.actor.optimizer, grads)
        soft_update(target_pairs(model.policy), model.tau)
