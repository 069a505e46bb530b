"""N independent DDPG learners of one shape in one process: their parameters stacked, one batched product per
layer (``baddbmm`` forward, ``bmm`` backward), one fused Adam call per network for all N.

Each learner computes what :func:`gim.ddpg_step.manual_ddpg_step` computes for it alone (the same critic step, actor
step and soft update, on its own batch), so each learner's parameters equal its lone run's within the rounding
of a batched product against a plain one (``tests/test_speed.py``); the element-wise parts (ReLU and tanh
backward, Adam, the soft update) are the same kernels on stacked tensors.  On one CPU thread it saves the
per-operation dispatch of N updates; on a GPU it turns N small products into one (``gim bench batched``).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch as th


@dataclass
class Stack:
    """One network's layers for N learners: ``weights[i]`` is [N, out, in], ``biases[i]`` [N, 1, out]."""

    weights: list[th.Tensor]
    biases: list[th.Tensor]

    def params(self) -> list[th.Tensor]:
        return [t for pair in zip(self.weights, self.biases, strict=True) for t in pair]


def stack_layers(per_learner: list[list]) -> Stack:
    """Stack the ``Linear`` layers of N networks of one shape (lists as :func:`gim.ddpg_step.mlp_networks` gives)."""
    with th.no_grad():
        weights = [th.stack([ls[i].weight for ls in per_learner]).contiguous() for i in range(len(per_learner[0]))]
        biases = [th.stack([ls[i].bias for ls in per_learner]).unsqueeze(1).contiguous() for i in range(len(weights))]
    return Stack(weights, biases)


def forward(net: Stack, x: th.Tensor) -> list[th.Tensor]:
    """Every layer's output, [N, B, out], of N ReLU MLPs on their own inputs ``x`` [N, B, in]."""
    outs = []
    last = len(net.weights) - 1
    for i, (w, b) in enumerate(zip(net.weights, net.biases, strict=True)):
        x = th.baddbmm(b, x, w.transpose(1, 2))
        if i < last:
            x = th.relu(x)
        outs.append(x)
    return outs


def backward(net: Stack, x: th.Tensor, outs: list, g: th.Tensor, weights: bool) -> tuple[list, th.Tensor]:
    """Back through N ReLU MLPs from ``g`` [N, B, out]: the gradients in :meth:`Stack.params`'s order when
    ``weights`` (else an empty list), and the gradient at the input ``x``."""
    grads: list = [None] * (2 * len(net.weights)) if weights else []
    for i in range(len(net.weights) - 1, -1, -1):
        w = net.weights[i]
        if weights:
            grads[2 * i + 1] = g.sum(1, keepdim=True)
            grads[2 * i] = th.bmm(g.transpose(1, 2), outs[i - 1] if i > 0 else x)
        if i > 0 or not weights:
            g = th.bmm(g, w)
            if i > 0:
                g = th.ops.aten.threshold_backward(g, outs[i - 1], 0)
    return grads, g


class FusedAdam:
    """Adam over a list of stacked tensors through torch's fused kernel (element-wise, so each learner's slice
    gets what its own Adam would give: one step count, shared by the N learners stepping together)."""

    def __init__(self, params: list[th.Tensor], lr: float, betas=(0.9, 0.999), eps: float = 1e-8) -> None:
        self.params, self.lr, self.betas, self.eps = params, float(lr), tuple(betas), float(eps)
        self.exp_avg = [th.zeros_like(p) for p in params]
        self.exp_avg_sq = [th.zeros_like(p) for p in params]
        self.steps = [th.zeros((), dtype=th.float32, device=p.device) for p in params]

    def step(self, grads: list[th.Tensor]) -> None:
        th._foreach_add_(self.steps, 1)
        th._fused_adam_(
            self.params,
            grads,
            self.exp_avg,
            self.exp_avg_sq,
            [],
            self.steps,
            amsgrad=False,
            lr=self.lr,
            beta1=self.betas[0],
            beta2=self.betas[1],
            weight_decay=0.0,
            eps=self.eps,
            maximize=False,
            grad_scale=None,
            found_inf=None,
        )


@dataclass
class Batch:
    """N learners' replay samples stacked: observations [N, B, obs], actions [N, B, act], the rest [N, B, 1]."""

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    rewards: th.Tensor
    dones: th.Tensor

    @classmethod
    def stack(cls, samples: list) -> Batch:
        """From N of SB3's ``ReplayBufferSamples`` of one batch size."""
        return cls(*(th.stack([getattr(s, k) for s in samples]) for k in cls.__dataclass_fields__))


class BatchedDDPG:
    """N DDPG learners (actor, critic, their targets, two Adams each) whose updates run as one.

    Built from N SB3 models of one shape (:meth:`from_models`, which copies their parameters); after updating,
    :meth:`write_back` copies each learner's parameters into its model.  The learners share ``gamma``, ``tau``
    and the learning rates, as one method's seeds do."""

    def __init__(self, nets: list[tuple], gamma: float, tau: float, actor_adam: dict, critic_adam: dict) -> None:
        self.n = len(nets)
        self.actor, self.actor_target, self.critic, self.critic_target = (
            stack_layers([n[k] for n in nets]) for k in range(4)
        )
        self.gamma, self.tau = float(gamma), float(tau)
        self.actor_adam = FusedAdam(self.actor.params(), **{k: actor_adam[k] for k in ("lr", "betas", "eps")})
        self.critic_adam = FusedAdam(self.critic.params(), **{k: critic_adam[k] for k in ("lr", "betas", "eps")})

    @classmethod
    def from_models(cls, models: list) -> BatchedDDPG:
        from gim.ddpg_step import mlp_networks

        nets = [mlp_networks(m, critics=("ContinuousCritic",)) for m in models]  # a scalar critic: DDPG's loss
        if any(n is None for n in nets):
            raise ValueError("batched DDPG needs SB3's DDPG MLP policy (tanh actor, one scalar ReLU Q network)")
        if any(m.actor.optimizer.state or m.critic.optimizer.state for m in models):
            raise ValueError("batched DDPG starts its own Adam state: give it learners that have not updated yet")
        shapes = {tuple(tuple(lin.weight.shape) for net in n for lin in net) for n in nets}
        if len(shapes) != 1:
            raise ValueError(f"batched DDPG needs learners of one shape, got {len(shapes)} shapes")
        if any(getattr(m, "pre_tanh_penalty", 0.0) > 0 for m in models):
            raise ValueError("batched DDPG computes DDPG's actor loss alone: no pre_tanh_penalty")
        first = models[0]
        for m in models[1:]:
            if (m.gamma, m.tau) != (first.gamma, first.tau):
                raise ValueError("batched DDPG needs one gamma and one tau for all learners")
        groups = first.actor.optimizer.param_groups[0], first.critic.optimizer.param_groups[0]
        if any(g["weight_decay"] or g.get("amsgrad") for g in groups):
            raise ValueError("batched DDPG's Adam has no weight decay and no AMSGrad")
        adam = ("lr", "betas", "eps")
        for m in models[1:]:
            theirs = m.actor.optimizer.param_groups[0], m.critic.optimizer.param_groups[0]
            if any(g[k] != h[k] for g, h in zip(groups, theirs, strict=True) for k in adam):
                raise ValueError("batched DDPG needs one Adam setting (lr, betas, eps) for all learners")
        return cls(nets, first.gamma, first.tau, *groups)

    def act(self, obs: th.Tensor) -> th.Tensor:
        """Each learner's deterministic action for its own observation: ``obs`` [N, obs] -> [N, act]."""
        with th.no_grad():
            return th.tanh(forward(self.actor, obs.unsqueeze(1))[-1]).squeeze(1)

    def step(self, d: Batch) -> None:
        """One gradient step of every learner on its own batch (critic, actor, soft update)."""
        obs = d.observations
        with th.no_grad():
            next_actions = th.tanh(forward(self.actor_target, d.next_observations)[-1])
            next_q = forward(self.critic_target, th.cat([d.next_observations, next_actions], dim=2))[-1]
            target = d.rewards + (1 - d.dones) * self.gamma * next_q
            x = th.cat([obs, d.actions], dim=2)
            outs = forward(self.critic, x)
            q = outs[-1]
            grads, _ = backward(self.critic, x, outs, (q - target) * (2.0 / q[0].numel()), weights=True)
            self.critic_adam.step(grads)
            a_outs = forward(self.actor, obs)
            action = th.tanh(a_outs[-1])
            x = th.cat([obs, action], dim=2)
            outs = forward(self.critic, x)
            q = outs[-1]
            _, g = backward(self.critic, x, outs, th.full_like(q, -1.0 / q[0].numel()), weights=False)
            g = th.ops.aten.tanh_backward(g[:, :, obs.shape[2] :].contiguous(), action)
            grads, _ = backward(self.actor, obs, a_outs, g, weights=True)
            self.actor_adam.step(grads)
            for net, target_net in ((self.critic, self.critic_target), (self.actor, self.actor_target)):
                th._foreach_mul_(target_net.params(), 1 - self.tau)
                th._foreach_add_(target_net.params(), net.params(), alpha=self.tau)

    def write_back(self, models: list) -> None:
        """Copy learner ``i``'s parameters (networks and targets) into ``models[i]``."""
        from gim.ddpg_step import mlp_networks

        with th.no_grad():
            for i, m in enumerate(models):
                for stack, layers in zip(
                    (self.actor, self.actor_target, self.critic, self.critic_target), mlp_networks(m), strict=True
                ):
                    for lin, w, b in zip(layers, stack.weights, stack.biases, strict=True):
                        lin.weight.copy_(w[i])
                        lin.bias.copy_(b[i, 0])
