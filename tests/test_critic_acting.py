"""Acting by the critic over continuous actions (``method.acting=critic`` for IM-MORL, OLS and TLO)."""

import itertools

import gymnasium as gym
import numpy as np
import pytest
import torch

from gim.config import compose
from gim.morl.critic_acting import CriticActingDDPG, action_grid, best_candidates
from gim.morl.protocol import run_protocol
from gim.morl.rules import PAPER_RULES, rule_differences, rules_of


def test_the_grid_is_every_point_of_minus_one_zero_one_to_the_d():
    grid = action_grid(4)
    assert grid.shape == (81, 4) and grid.dtype == torch.float32
    assert grid[0].tolist() == [-1, -1, -1, -1] and grid[40].tolist() == [0, 0, 0, 0] and grid[80].tolist() == [1] * 4
    assert {tuple(r) for r in grid.tolist()} == set(itertools.product((-1.0, 0.0, 1.0), repeat=4))


def test_the_best_candidate_is_the_highest_scored_and_the_actor_wins_a_tie():
    grid = action_grid(2)  # 9 points
    obs = torch.tensor([[0.9, -0.2], [0.0, 0.0], [0.3, 0.3]])
    actor = torch.tensor([[0.5, 0.5], [0.2, -0.1], [0.3, 0.3]])

    def values(o, a):  # the nearer the action to the observation, the better
        return -((a - o) ** 2).sum(dim=1)

    best = best_candidates(obs, actor, grid, values)
    # row 0: (1, 0) scores -0.05, the actor's (0.5, 0.5) -0.65; row 1: the grid's (0, 0) scores 0, the actor's
    # -0.05; row 2: the actor's own action scores 0, no grid point does
    np.testing.assert_allclose(best, [[1.0, 0.0], [0.0, 0.0], [0.3, 0.3]])
    flat = best_candidates(obs, actor, grid, lambda o, a: torch.zeros(len(o)))
    assert torch.equal(flat, actor)  # every candidate ties: the actor's action


def _quadratic_critic(model, target):
    """Set the critic so that Q(s, a) does not depend on s and is highest at the grid point ``target``: the last
    layer reads a first hidden layer of |a_i - target_i| units (through ReLU pairs), with negative weights."""
    q = model.critic.qf0
    obs_dim = model.observation_space.shape[0]
    with torch.no_grad():
        for layer in q:
            if isinstance(layer, torch.nn.Linear):
                layer.weight.zero_()
                layer.bias.zero_()
        first, second, last = (m for m in q if isinstance(m, torch.nn.Linear))
        for i, t in enumerate(target):  # units 2i, 2i+1: relu(a_i - t), relu(t - a_i)
            first.weight[2 * i, obs_dim + i], first.bias[2 * i] = 1.0, -t
            first.weight[2 * i + 1, obs_dim + i], first.bias[2 * i + 1] = -1.0, t
            second.weight[i, 2 * i], second.weight[i, 2 * i + 1] = 1.0, 1.0  # |a_i - t|
        last.weight[0, : len(target)] = -1.0  # Q = -sum_i |a_i - t_i|


def test_a_ddpg_acting_by_its_critic_serves_the_critics_best_candidate_and_adds_the_noise_in_training():
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    from gim.ddpg import PolicyDDPG, deterministic_actor, quiet_logger
    from gim.morl.playback import CandidatesChoice, actor_from_params

    env = gym.make("MountainCarContinuous-v0")  # a [-1, 1] box, as the robot's wheel controls
    model = CriticActingDDPG(
        "MlpPolicy", env, policy_kwargs={"net_arch": [8, 8]}, learning_starts=0, seed=0, device="cpu", acting="critic"
    )
    model.set_logger(quiet_logger())
    _quadratic_critic(model, [1.0])
    with torch.no_grad():  # the actor says -0.4 everywhere
        model.actor.mu[-2].weight.zero_()
        model.actor.mu[-2].bias.fill_(float(np.arctanh(-0.4)))
    obs = np.array([-0.5, 0.01], dtype=np.float32)
    assert deterministic_actor(model)(obs).tolist() == pytest.approx([1.0])  # the grid's 1 beats the actor's -0.4
    assert model.actor_beaten(np.stack([obs, obs + 0.1])) == 1.0 and np.isnan(model.actor_beaten(np.zeros((0, 2))))
    assert model.predict(obs)[0].tolist() == pytest.approx([1.0])
    assert model.predict(np.stack([obs, obs]))[0].shape == (2, 1)
    model._last_obs = obs.reshape(1, -1)
    action, buffer_action = model._sample_action(0, None, 1)
    np.testing.assert_allclose(action, [[1.0]])
    assert np.array_equal(action, buffer_action)
    _quadratic_critic(model, [0.0])  # the grid's 0 is the best: the noise around it
    assert deterministic_actor(model)(obs).tolist() == pytest.approx([0.0])
    np.random.seed(0)  # SB3's OU noise draws from numpy's global stream
    noise = OrnsteinUhlenbeckActionNoise(np.zeros(1), np.full(1, 0.3))
    noisy = [model._sample_action(0, noise, 1)[0][0, 0] for _ in range(50)]
    np.random.seed(0)
    same = OrnsteinUhlenbeckActionNoise(np.zeros(1), np.full(1, 0.3))
    np.testing.assert_allclose(noisy, [np.clip(0.0 + same()[0], -1, 1) for _ in range(50)], atol=1e-7)
    assert len(set(noisy)) == 50  # the best candidate, 0, plus the noise, clipped to the box
    _quadratic_critic(model, [-0.4])  # now the actor's own action is the best
    assert deterministic_actor(model)(obs).tolist() == pytest.approx([-0.4])
    assert model.actor_beaten(np.stack([obs, obs + 0.1])) == 0.0
    member = actor_from_params(
        {k: v for k, v in model.policy.state_dict().items() if k.startswith(("actor.", "critic.qf0."))}
    )
    assert isinstance(member, CandidatesChoice) and member.grid.shape == (3, 1)
    np.testing.assert_allclose(member(torch.as_tensor(obs).unsqueeze(0)), [[-0.4]], rtol=1e-6)
    model.acting = "actor"  # the actor's output again, through the learner's own path
    assert deterministic_actor(model)(obs).tolist() == pytest.approx([-0.4])
    with pytest.raises(ValueError, match="acting must be 'actor' or 'critic'"):
        CriticActingDDPG("MlpPolicy", env, acting="random")
    with pytest.raises(ValueError, match=r"needs the action box \[-1, 1\]\^d"):
        CriticActingDDPG("MlpPolicy", gym.make("Pendulum-v1"), acting="critic")  # a [-2, 2] box
    assert not issubclass(PolicyDDPG, CriticActingDDPG)  # acting by the actor is the learner's own class
    env.close()


def test_tlo_scores_its_candidates_by_its_thresholded_objective():
    from gim.morl.methods.tlo import tlo_objective

    q = torch.tensor([[2.0, 5.0], [-1.0, 3.0]])
    # clamp(q_0, max=1) + 0.01 q_1: 1 + 0.05, -1 + 0.03
    assert tlo_objective(q, 0, 1.0, 0.01).tolist() == pytest.approx([1.05, -0.97])
    assert tlo_objective(q, 1, 4.0, 0.5).tolist() == pytest.approx([4.0 + 1.0, 3.0 - 0.5])


@pytest.mark.parametrize("method", ["im_morl", "ols", "tlo"])
def test_an_atomic_learner_acting_by_its_critic_records_the_rule_and_plays_back_by_its_critic(
    tmp_path, monkeypatch, method
):
    from gim.morl.coverage_set import CoverageSetAgent
    from gim.morl.critic_acting import CriticActing

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    cfg = compose([f"method={method}", "method.acting=critic", f"runs_dir={tmp_path}"])
    summary = run_protocol(cfg, progress=False)
    assert summary["rules"]["atomic_acting"] == "critic"
    assert 0 <= summary["method_metrics"]["atomic_actor_beaten"] <= 1
    line = PAPER_RULES["atomic_acting"][1].format(value="critic")
    assert line in rule_differences([summary["rules"]])
    assert "the grid {-1, 0, 1}^4" in line
    folder = tmp_path / "morl" / "ts" / "stationary" / method / "seed0"
    agent = CoverageSetAgent(folder)
    w = np.asarray(agent.run.test_preferences[0])
    member = agent.member(w)
    assert any(k.startswith("critic.qf0.") for k in member.params)
    # the member plays what a learner acting by that critic would serve: rebuild one and load the member's weights
    from gim.ddpg import make_ddpg

    env = agent.env()
    model_cls = CriticActingDDPG
    extra = {"acting": "critic"}
    if method == "tlo":
        from gim.morl.methods.tlo import CriticActingTLODDPG

        model_cls = CriticActingTLODDPG
        extra |= {"n_objectives": 2, "primary": int(cfg.scenario.tlo_objective), "c": float(cfg.method.c)}
        extra |= {"threshold": float(member.threshold)}
    model = make_ddpg(model_cls, env, cfg.method.ddpg, 0, "cpu", True, **extra)
    assert isinstance(model, CriticActing)
    model.policy.load_state_dict(member.params, strict=False)
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(agent.eval(obs, w), model.predict(obs)[0], atol=1e-6)
    env.close()


def test_the_default_is_the_papers_ddpg_for_every_atomic_learner():
    for method in ("im_morl", "ols", "tlo"):
        rules = rules_of(compose([f"method={method}"]))
        assert rules["atomic_acting"] == "actor" and "hddpg_acting" not in rules
        assert not any("wheel controls" in x for x in rule_differences([rules]))
    assert "atomic_acting" not in rules_of(compose(["method=gim_morl"]))


@pytest.mark.parametrize(
    "scenario, group, method, seed",
    [("ts", "stationary", "im_morl", 0), ("sar", "stationary", "tlo", 3), ("rg", "nonstationary", "ols", 5)],
)
def test_an_atomic_learner_acting_by_its_actor_hashes_as_before_the_option(scenario, group, method, seed):
    """The packed records of the one-commit run of ``d4b6944`` (before ``method.acting`` existed for these
    learners) keep their config hash: their finished runs are still recognised, and skipped, at this commit."""
    import json
    from pathlib import Path

    from gim.morl.protocol import _hash_of_run

    record = Path(__file__).parents[1] / "docs/data/reproduce-d4b6944/morl" / scenario / group / method / f"seed{seed}"
    stored = json.loads((record / "checkpoint" / "state.json").read_text())["config_hash"]
    runs = "/work/main/runs/reproduce-d4b6944"  # the run's runs_dir and skills, as its scripts passed them
    overrides = [f"scenario={scenario}", f"stationary={str(group == 'stationary').lower()}", f"method={method}"]
    overrides += [f"seed={seed}", f"skills={runs}/skills/gime/seed{seed}/library", f"runs_dir={runs}"]
    assert _hash_of_run(compose(["budget=default", *overrides])) == stored
    assert _hash_of_run(compose(["budget=default", *overrides, "method.acting=critic"])) != stored


def test_each_atomic_learner_builds_its_own_class_by_default_and_the_critic_acting_one_when_asked():
    """``acting=actor``: the learners' own classes (PolicyDDPG, TLODDPG); ``critic``: their critic-acting
    subclasses, with the same replay buffers (relabelled for IM-MORL and OLS, vector rewards for TLO)."""
    from gim.ddpg import PolicyDDPG
    from gim.envs import make_env
    from gim.morl.critic_acting import CriticActing
    from gim.morl.methods import method_class
    from gim.morl.methods.tlo import TLODDPG, CriticActingTLODDPG
    from gim.morl.replay import RelabellingReplayBuffer, VectorRewardReplayBuffer

    expected = {"im_morl": (PolicyDDPG, CriticActingDDPG), "ols": (PolicyDDPG, CriticActingDDPG)}
    expected["tlo"] = (TLODDPG, CriticActingTLODDPG)
    for name, classes in expected.items():
        for acting, cls in zip(("actor", "critic"), classes, strict=True):
            cfg = compose([f"method={name}", f"method.acting={acting}"])
            method = method_class(name)(cfg, make_env(cfg), 0, device="cpu")
            model = method.model if name == "im_morl" else method.agent.model
            assert type(model) is cls and isinstance(model, CriticActing) == (acting == "critic")
            buffer = VectorRewardReplayBuffer if name == "tlo" else RelabellingReplayBuffer
            assert type(model.replay_buffer) is buffer
            metrics = method.run_metrics()  # only acting by the critic adds a metric: default records stay
            assert list(metrics) == (["atomic_actor_beaten"] if acting == "critic" else [])
            method.close()


def test_tlo_acting_by_its_critic_follows_its_threshold():
    """The same critic, two thresholds: below the first, the candidate with the larger secondary value wins (the
    primary is clamped alike); above it, the one with the larger primary value."""
    from gim.envs import make_env
    from gim.morl.methods import method_class

    cfg = compose(["method=tlo", "method.acting=critic"])
    method = method_class("tlo")(cfg, make_env(cfg), 0, device="cpu")
    model = method.agent.model
    obs_dim = model.observation_space.shape[0]
    q = model.critic.qf0
    first, second, last = (m for m in q if isinstance(m, torch.nn.Linear))
    primary = model.primary
    with torch.no_grad():
        for layer in (first, second, last):
            layer.weight.zero_()
            layer.bias.zero_()
        # hidden units: relu(a_0), relu(-a_0); Q_primary = 2 relu(a_0), Q_secondary = relu(-a_0)
        first.weight[0, obs_dim], first.weight[1, obs_dim] = 1.0, -1.0
        second.weight[0, 0], second.weight[1, 1] = 1.0, 1.0
        last.weight[primary, 0], last.weight[1 - primary, 1] = 2.0, 1.0
        model.actor.mu[-2].weight.zero_()
        model.actor.mu[-2].bias.zero_()  # the actor says 0: Q = (0, 0)
    obs = torch.zeros(1, obs_dim)
    model.threshold = 10.0  # a_0 = 1 gives primary 2 (under the threshold), a_0 = -1 gives 0.01 * 1
    assert model.greedy_actions(obs)[0, 0].item() == 1.0
    model.threshold = 0.0  # the primary clamps to 0 wherever a_0 >= 0: the secondary decides, a_0 = -1
    assert model.greedy_actions(obs)[0, 0].item() == -1.0
    method.close()
