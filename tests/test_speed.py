"""The faster update gives SB3's numbers: bit for bit where the change is exact, within a stated tolerance where not.

Speed itself is measured by ``gim bench update`` (ratios in one process), never asserted here.
"""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import DDPG

from gim.config import compose
from gim.ddpg import ActsFromTheStart, LeanActing, LeanUpdate, configure_torch, make_ddpg, quiet_logger, resolve_device
from gim.errors import UserError


class LeanDDPG(LeanUpdate, DDPG):
    def train(self, gradient_steps, batch_size=100):
        assert self._lean()  # the lean path, not SB3's, is what runs
        return super().train(gradient_steps, batch_size)


def _learn(cls, fused=False, steps=400, **extra):
    env = gym.make("Pendulum-v1")
    kwargs = {"net_arch": [32, 32]}
    if fused:
        kwargs["optimizer_kwargs"] = {"fused": True}
    model = cls(
        "MlpPolicy", env, learning_starts=100, batch_size=32, seed=3, device="cpu", policy_kwargs=kwargs, **extra
    )
    model.set_logger(quiet_logger())
    model.learn(steps)
    return {k: v.clone() for k, v in model.policy.state_dict().items()}


class Acting(ActsFromTheStart, DDPG):
    """SB3's acting from the first step: the baseline of the lean acting path."""


class LeanActingDDPG(LeanUpdate, ActsFromTheStart, LeanActing, DDPG):
    """What IM-MORL, OLS and HDDPG are built from."""

    def predict(self, *args, **kwargs):
        raise AssertionError("SB3's predict() ran: the lean acting path was not taken")


def test_the_lean_acting_path_gives_sb3s_actions_and_parameters_bit_for_bit():
    """Pendulum's actions lie in [-2, 2], so the scaling and the OU noise (dt 1: large) are on the path; an update
    every 2 steps toggles the training mode between actions, as phase 2's learners do."""
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    def noise():
        return OrnsteinUhlenbeckActionNoise(np.zeros(1), 0.3 * np.ones(1), theta=0.15, dt=1.0)

    sb3 = _learn(Acting, steps=300, action_noise=noise(), train_freq=2)
    lean = _learn(LeanActingDDPG, steps=300, action_noise=noise(), train_freq=2)
    for k in sb3:
        assert torch.equal(sb3[k], lean[k]), k


def test_the_lean_update_gives_sb3s_parameters_bit_for_bit():
    sb3, lean = _learn(DDPG), _learn(LeanDDPG)
    assert sb3.keys() == lean.keys()
    for k in sb3:
        assert torch.equal(sb3[k], lean[k]), k


class AutogradLeanDDPG(LeanDDPG):
    """The lean update's autograd path (``manual_update`` off): the baseline of the written-out step."""

    manual_update = False


@pytest.mark.parametrize("fused", [False, True])
def test_the_written_out_step_gives_the_autograd_paths_parameters_bit_for_bit(monkeypatch, fused):
    """``manual_ddpg_step`` (no autograd, fused Adam's kernel called directly) against the lean update's
    autograd path and against SB3's own ``train()``, with torch's default and fused Adam: the same numbers."""
    import gim.ddpg

    calls = []
    step = gim.ddpg.manual_ddpg_step
    monkeypatch.setattr(gim.ddpg, "manual_ddpg_step", lambda *a: (calls.append(1), step(*a)))
    manual = _learn(LeanDDPG, fused=fused)
    assert len(calls) == 300  # 400 steps, learning from step 100: the written-out step ran every time
    autograd, sb3 = _learn(AutogradLeanDDPG, fused=fused), _learn(DDPG, fused=fused)
    assert len(calls) == 300
    for k in sb3:
        assert torch.equal(autograd[k], manual[k]), k
        assert torch.equal(sb3[k], manual[k]), k


def test_the_written_out_step_is_taken_only_for_the_mlp_it_computes():
    from gim.ddpg import mlp_networks

    env = gym.make("Pendulum-v1")
    plain = LeanDDPG("MlpPolicy", env, policy_kwargs={"net_arch": [8, 8]}, device="cpu")
    assert [len(n) for n in mlp_networks(plain)] == [3, 3, 3, 3]
    tanh = LeanDDPG("MlpPolicy", env, policy_kwargs={"net_arch": [8], "activation_fn": torch.nn.Tanh}, device="cpu")
    assert mlp_networks(tanh) is None
    twin = LeanDDPG("MlpPolicy", env, policy_kwargs={"net_arch": [8], "n_critics": 2}, device="cpu")
    assert mlp_networks(twin) is None


def test_fused_adam_stays_within_rounding_of_the_default_adam():
    """The fused kernel is the same algorithm in another order of float32 operations: after 300 updates of a run
    whose actions feed back into the data, the parameters differ by rounding only.  float32's epsilon is 1.2e-7;
    300 steps of lr 1e-3 moving weights of order 1 leave differences of order 1e-6 (seen: 3.9e-6), far below the
    1e-3 that a single Adam step moves a weight."""
    plain, fused = _learn(DDPG), _learn(DDPG, fused=True)
    worst = max((plain[k] - fused[k]).abs().max().item() for k in plain)
    assert 0 < worst < 1e-4


def test_every_learner_gets_fused_adam_by_default_and_can_turn_it_off():
    env = gym.make("Pendulum-v1")
    cfg = compose(["method=im_morl"])
    model = make_ddpg(DDPG, env, cfg.method.ddpg, 0)
    assert model.actor.optimizer.defaults["fused"] is True and model.critic.optimizer.defaults["fused"] is True
    off = make_ddpg(DDPG, env, compose(["method=im_morl", "method.ddpg.fused_adam=false"]).method.ddpg, 0)
    assert not off.actor.optimizer.defaults.get("fused")


def test_tlo_has_one_critic_network_with_a_head_per_objective():
    from gim.morl.methods.tlo import TLODDPG, VectorCritic

    env = gym.make("Pendulum-v1")
    model = TLODDPG("MlpPolicy", env, n_objectives=3, policy_kwargs={"net_arch": [16]}, seed=0, device="cpu")
    assert isinstance(model.critic, VectorCritic) and isinstance(model.critic_target, VectorCritic)
    obs, act = torch.zeros(5, 3), torch.zeros(5, 1)
    q = model.critic(obs, act)
    assert len(q) == 3 and all(t.shape == (5, 1) for t in q)
    linear = [m for m in model.critic.modules() if isinstance(m, torch.nn.Linear)]
    assert len(linear) == 2 and linear[-1].out_features == 3  # one hidden layer, one 3-wide head


def test_the_device_is_config_and_a_missing_gpu_is_one_clear_error():
    assert resolve_device(compose([]).compute) == ("cuda" if torch.cuda.is_available() else "cpu")
    assert resolve_device(compose(["compute.device=cpu"]).compute) == "cpu"
    if not torch.cuda.is_available():
        with pytest.raises(UserError, match="compute.device=cuda but torch sees no GPU"):
            resolve_device(compose(["compute.device=cuda"]).compute)
    assert configure_torch(compose(["compute.device=cpu"]).compute) == "cpu"
    assert torch.get_num_threads() == 1


def test_a_skill_library_follows_the_device(tmp_path):
    from conftest import constant_library

    lib = constant_library(tmp_path).to("cpu")
    assert lib.device == "cpu"
    out = lib.act(3, np.zeros(144, dtype=np.float32))
    assert out.shape == (4,) and out[0] == pytest.approx(-0.9 + 0.2 * 3, abs=1e-6)


def test_make_ddpgs_lean_path_gives_sb3s_parameters_and_episodes_bit_for_bit():
    """``make_ddpg`` with ``compute.lean_update`` (the lean vector env without the info deepcopy, the mode-free
    policy, lean acting and update) against the same class with it off (SB3's own code everywhere), on Pendulum
    (actions in [-2, 2]: the scaling is on the path) with the default budget's OU noise and an update every
    2 steps, the episodes' returns read from the Monitor both use."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from gim.ddpg import LeanVecEnv, ModeFree, PolicyDDPG

    d = compose(["method=im_morl", "method.ddpg.net_arch=[32,32]", "method.ddpg.learning_starts=100"]).method.ddpg
    d.train_freq = 2

    def learn(lean):
        model = make_ddpg(PolicyDDPG, gym.make("Pendulum-v1"), d, 5, lean=lean)
        model.learn(600)
        returns = [e["r"] for e in model.ep_info_buffer]
        return model, {k: v.clone() for k, v in model.policy.state_dict().items()}, returns

    sb3, sb3_params, sb3_returns = learn(False)
    lean, lean_params, lean_returns = learn(True)
    assert type(sb3.env) is DummyVecEnv and not isinstance(sb3.policy, ModeFree)
    assert type(lean.env) is LeanVecEnv and isinstance(lean.policy, ModeFree)
    assert len(lean_returns) == 3 and lean_returns == sb3_returns
    for k in sb3_params:
        assert torch.equal(sb3_params[k], lean_params[k]), k


def test_a_policy_with_dropout_is_not_mode_free():
    from gim.ddpg import mode_free

    assert mode_free(torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.ReLU(), torch.nn.Linear(4, 1)))
    assert not mode_free(torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.Dropout(0.1)))
    assert not mode_free(torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.BatchNorm1d(4)))


@pytest.mark.parametrize("method", ["im_morl", "gim_morl"])
def test_a_methods_training_blocks_are_the_same_on_the_lean_path_and_sb3s(tmp_path, method):
    """Two TS training blocks of IM-MORL (relabelling buffer, RFPB's policy rebuilt per block) and of GIM-MORL
    (HDDPG over SkillExecution: info dicts with vector rewards, terminated episodes), lean path on and off:
    the same episodes and the same parameters, bit for bit (fused Adam off on both: it differs by rounding)."""
    from gim.envs import make_env
    from gim.morl.methods import method_class

    from conftest import constant_library

    library = constant_library(tmp_path) if method == "gim_morl" else None

    def blocks(lean):
        cfg = compose(
            [f"method={method}", "scenario=ts", "method.ddpg.fused_adam=false", f"compute.lean_update={lean}"]
        )
        m = method_class(method)(cfg, make_env(cfg), 0, library)
        episodes = [r for b in range(2) for r in m.train_block(b, 3)[1]]
        params = {k: v.clone() for k, v in m.model.policy.state_dict().items()}
        env_type = type(m.model.env).__name__
        m.close()
        return [(r.length, r.vector_return.tolist()) for r in episodes], params, env_type

    sb3_eps, sb3_params, sb3_env = blocks(False)
    lean_eps, lean_params, lean_env = blocks(True)
    assert (sb3_env, lean_env) == ("DummyVecEnv", "LeanVecEnv")
    assert len(lean_eps) == 6 and lean_eps == sb3_eps
    for k in sb3_params:
        assert torch.equal(sb3_params[k], lean_params[k]), k


def test_the_lean_vector_env_steps_as_sb3s_through_termination_and_truncation():
    """A TS env in 40-step episodes, driven straight ahead for 90 steps (truncated episodes), then started 0.5 m
    in front of a treasure (reached: terminated, auto-reset): observations, rewards, dones and infos (the
    terminal observation and the vector reward included) equal DummyVecEnv's."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from gim.ddpg import LeanVecEnv
    from gim.envs import make_env
    from gim.envs.wrappers import LinearScalarisation

    cfg = compose(["scenario=ts", "env.sim.episode_steps=40"])
    pair = [cls([lambda: Monitor(LinearScalarisation(make_env(cfg), [0.5, 0.5]))]) for cls in (DummyVecEnv, LeanVecEnv)]
    for v in pair:
        v.seed(3)
    assert np.array_equal(*[v.reset() for v in pair])
    ahead = np.array([[1.0, 1.0, 1.0, 1.0]], dtype=np.float32)
    ends = {"terminated": 0, "truncated": 0}

    def steps(n):
        for _ in range(n):
            (o1, r1, d1, i1), (o2, r2, d2, i2) = [v.step(ahead) for v in pair]
            assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and np.array_equal(d1, d2)
            assert i1[0].keys() == i2[0].keys()
            for k in i1[0]:
                if k == "episode":  # Monitor's return and length (its "t" is the wall clock)
                    assert (i1[0][k]["r"], i1[0][k]["l"]) == (i2[0][k]["r"], i2[0][k]["l"])
                else:
                    assert np.array_equal(np.asarray(i1[0][k], dtype=object), np.asarray(i2[0][k], dtype=object)), k
            if d1[0]:
                ends["truncated" if i1[0]["TimeLimit.truncated"] else "terminated"] += 1

    steps(90)
    x, y = map(float, pair[0].envs[0].unwrapped.objects[0].xy)
    for v in pair:
        v.set_options({"pose": (x - 0.5, y, 0.0)})
    assert np.array_equal(*[v.reset() for v in pair])
    steps(5)
    assert ends == {"terminated": 1, "truncated": 2}, ends


def test_the_update_floor_counts_every_product_of_a_ddpg_update():
    from gim.bench import update_gemms

    g = update_gemms(64, 144, 4, [400, 300])
    # forward passes: target actor 3, target critic 3, critic 3, actor 3, critic 3; backward: critic 3 weight +
    # 2 input products, critic 3 input products to the action, actor 3 weight + 2 input products
    assert len(g) == 15 + 5 + 3 + 5
    assert ((64, 148), (148, 400)) in g and ((148, 64), (64, 400)) in g and ((64, 400), (400, 148)) in g
    assert all(a[1] == b[0] for a, b in g)  # every product is well-formed


@pytest.mark.parametrize("threshold", [0.0, 1e9])  # the primary objective clamped, and never clamped
def test_tlos_written_out_step_gives_its_autograd_steps_parameters_bit_for_bit(threshold):
    """TLO's update (vector critic, thresholded actor objective) written out against its autograd path, from the
    same parameters and the same sampled batches, with fused Adam (the default)."""
    import gymnasium as gym

    from gim.bench import _filled
    from gim.ddpg import mlp_networks
    from gim.morl.methods.tlo import TLODDPG

    class Spaces(gym.Env):
        observation_space = gym.spaces.Box(0.0, 1.0, (12,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    d = compose(["method=tlo", "method.ddpg.net_arch=[16,16]", "method.ddpg.learning_starts=0"]).method.ddpg
    models = []
    for manual in (True, False):
        m = _filled(make_ddpg(TLODDPG, Spaces(), d, 0, n_objectives=2), 300, n_objectives=2)
        m.threshold, m.manual_update = threshold, manual
        models.append(m)
    assert mlp_networks(models[0]) is not None
    models[1].policy.load_state_dict(models[0].policy.state_dict())
    for m in models:
        np.random.seed(7)
        m.train(40, 32)
    a, b = models[0].policy.state_dict(), models[1].policy.state_dict()
    for k in a:
        assert torch.equal(a[k], b[k]), k


def test_the_skill_critics_written_out_step_gives_its_autograd_steps_parameters_bit_for_bit(monkeypatch):
    """GIM-MORL's HDDPG update (the critic over the skills, the actor towards the best skill's centre) written out
    against its autograd path, from the same parameters and batches, with fused Adam (the default)."""
    import gymnasium as gym

    from gim.bench import _filled
    from gim.ddpg import mlp_networks
    from gim.morl.hddpg import SkillCriticHDDPG

    class Line(gym.Env):  # HDDPG's view: an observation, one action along the skill line
        observation_space = gym.spaces.Box(0.0, 1.0, (12,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        line = list(range(7))

    d = compose(["method=gim_morl", "method.ddpg.net_arch=[16,16]", "method.ddpg.learning_starts=0"]).method.ddpg
    models = []
    for manual in (True, False):
        m = _filled(make_ddpg(SkillCriticHDDPG, Line(), d, 0, skill_steps=5), 300)
        m.manual_update = manual
        models.append(m)
    assert mlp_networks(models[0], critics=("SkillCritic",)) is not None
    models[1].policy.load_state_dict(models[0].policy.state_dict())
    import gim.morl.hddpg

    calls, step = [], gim.morl.hddpg.skill_critic_step
    monkeypatch.setattr(gim.morl.hddpg, "skill_critic_step", lambda *a: (calls.append(1), step(*a)))
    for m in models:
        np.random.seed(11)
        m.train(40, 32)
    assert len(calls) == 40  # the written-out step ran for the first model only
    a, b = models[0].policy.state_dict(), models[1].policy.state_dict()
    for k in a:
        assert torch.equal(a[k], b[k]), k


def _learners(n: int, filled: bool = True):
    """Phase 2's atomic learner ([400, 300], fused Adam) on spaces only, seeds 0..n-1; filled: 200 random
    transitions in each buffer, a fifth of them terminal (so the TD target's ``1 - done`` is exercised)."""
    from gim.bench import box_env
    from gim.ddpg import PolicyDDPG

    d = compose(["method=im_morl", "budget.net_arch=[400,300]"]).method.ddpg  # as before smoke's 64-64
    models = [make_ddpg(PolicyDDPG, box_env(), d, s) for s in range(n)]
    if filled:
        for s, m in enumerate(models):
            rng = np.random.default_rng(s)
            for _ in range(200):
                o, o2 = rng.random((1, 144), dtype=np.float32), rng.random((1, 144), dtype=np.float32)
                done = np.array([rng.random() < 0.2])
                m.replay_buffer.add(o, o2, rng.uniform(-1, 1, (1, 4)), np.array([rng.normal()]), done, [{}])
    return models


def _samples(models, step: int):
    out = []
    for i, m in enumerate(models):
        np.random.seed(1000 * step + i)  # SB3's replay buffer samples with numpy's global generator
        out.append(m.replay_buffer.sample(64))
    return out


def test_n_batched_learners_each_get_what_they_would_get_alone(monkeypatch):
    """Three learners updated as one (stacked parameters, batched products) against the same three updated one by
    one with ``manual_ddpg_step`` on the same batches (terminal transitions among them): every gradient handed to
    Adam (the critic's from the TD target, then the actor's through the updated critic) within the products'
    rounding at the first step (1e-5 of the tensor's largest entry), within 1e-3 at the next two (Adam has
    turned the rounding into parameter differences of about 1 % of a step by then), and after 20 steps the
    parameters within a tenth of one Adam step (lr 1e-3)."""
    import gim.batched_ddpg
    import gim.ddpg_step
    from gim.batched_ddpg import Batch, BatchedDDPG
    from gim.ddpg_step import manual_ddpg_step, mlp_networks

    alone, together = _learners(3), _learners(3, filled=False)
    batched = BatchedDDPG.from_models(together)
    lone_grads, batched_grads = [], []
    adam, fused_step = gim.ddpg_step._adam, gim.batched_ddpg.FusedAdam.step
    monkeypatch.setattr(
        gim.ddpg_step, "_adam", lambda opt, g: (lone_grads.append(dict((id(p), x) for p, x in g)), adam(opt, g))
    )
    monkeypatch.setattr(
        gim.batched_ddpg.FusedAdam, "step", lambda self, g: (batched_grads.append(list(g)), fused_step(self, g))
    )
    for t in range(20):
        samples = _samples(alone, t)
        lone_grads.clear()
        batched_grads.clear()
        for m, s in zip(alone, samples, strict=True):
            manual_ddpg_step(m, mlp_networks(m), s)
        batched.step(Batch.stack(samples))
        if t >= 3:
            continue
        for i, m in enumerate(alone):
            nets = mlp_networks(m)
            for k, layers in ((0, nets[2]), (1, nets[0])):  # the critic's step, then the actor's
                lone = lone_grads[2 * i + k]
                for j, p in enumerate(p for lin in layers for p in (lin.weight, lin.bias)):
                    ref, got = lone[id(p)], batched_grads[k][j][i].reshape(lone[id(p)].shape)
                    assert (got - ref).abs().max() <= (1e-5 if t == 0 else 1e-3) * ref.abs().max(), (t, i, k, j)
    batched.write_back(together)
    start = _learners(1, filled=False)[0].policy.state_dict()
    for a, b in zip(alone, together, strict=True):
        for (k, va), vb in zip(a.policy.state_dict().items(), b.policy.state_dict().values(), strict=True):
            assert (va - vb).abs().max() < 1e-4, k
    assert not torch.equal(together[0].policy.state_dict()["actor.mu.0.weight"], start["actor.mu.0.weight"])


def test_batched_ddpg_refuses_what_it_does_not_compute():
    """TLO's vector critic, learners with Adam state already, and different Adam settings are refused."""
    from gim.batched_ddpg import BatchedDDPG
    from gim.bench import box_env
    from gim.ddpg_step import manual_ddpg_step, mlp_networks
    from gim.morl.methods.tlo import TLODDPG

    d = compose(["method=im_morl"]).method.ddpg
    with pytest.raises(ValueError, match="one scalar ReLU Q network"):
        BatchedDDPG.from_models([make_ddpg(TLODDPG, box_env(), d, 0, n_objectives=2)])
    stepped = _learners(1)[0]
    manual_ddpg_step(stepped, mlp_networks(stepped), _samples([stepped], 0)[0])
    with pytest.raises(ValueError, match="have not updated yet"):
        BatchedDDPG.from_models([stepped])
    other = _learners(2, filled=False)
    other[1].actor.optimizer.param_groups[0]["lr"] = 5e-4
    with pytest.raises(ValueError, match="one Adam setting"):
        BatchedDDPG.from_models(other)


def test_a_batched_learner_does_not_see_the_others_batches():
    """Learner 0's parameters after five batched steps are bit-identical whatever learner 1 is fed (and learner 1's
    are not)."""
    from gim.batched_ddpg import Batch, BatchedDDPG

    models = _learners(2)
    results = []
    for other_seed in (0, 1):
        batched = BatchedDDPG.from_models(_learners(2, filled=False))
        for t in range(5):
            mine = _samples(models[:1], t)[0]
            np.random.seed(77 + 100 * other_seed + t)
            batched.step(Batch.stack([mine, models[1].replay_buffer.sample(64)]))
        results.append([p.clone() for p in batched.actor.params() + batched.critic.params()])
    assert all(torch.equal(a[0], b[0]) for a, b in zip(*results, strict=True))
    assert not all(torch.equal(a[1], b[1]) for a, b in zip(*results, strict=True))


def _saturated(penalty: float, manual: bool = True):
    """Phase 2's atomic learner on spaces only, its actor saturated (last bias +20: every pre-tanh output about
    20, where float32's tanh is exactly 1 and its gradient 0) and ``pre_tanh_penalty`` set; 200 random
    transitions in its buffer."""
    from gim.bench import box_env
    from gim.ddpg import PolicyDDPG

    d = compose(["method=im_morl", f"method.ddpg.pre_tanh_penalty={penalty}"]).method.ddpg
    m = make_ddpg(PolicyDDPG, box_env(), d, 0)
    m.manual_update = manual
    with torch.no_grad():
        m.actor.mu[-2].bias.fill_(20.0)
        m.actor_target.mu[-2].bias.fill_(20.0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        o, o2 = rng.random((1, 144), dtype=np.float32), rng.random((1, 144), dtype=np.float32)
        m.replay_buffer.add(o, o2, rng.uniform(-1, 1, (1, 4)), np.array([rng.normal()]), np.array([False]), [{}])
    return m


def _mean_abs_pre_tanh(m) -> float:
    obs = torch.as_tensor(np.random.default_rng(1).random((64, 144), dtype=np.float32))
    with torch.no_grad():
        return float(m.actor.mu[:-1](obs).abs().mean())


def test_the_pre_tanh_penalty_pulls_a_saturated_actor_back_and_ddpgs_loss_does_not():
    """DDPG's loss reaches a saturated actor through tanh's vanishing gradient only: after 100 updates the
    pre-tanh output is where it was.  The penalty (0.01 * mean pre-tanh ** 2) has gradient 0.02 pre / n there, so
    Adam moves the last bias about lr (1e-3) per update towards 0: 100 updates take about 0.1 off, measurably."""
    configure_torch(compose([]).compute)
    plain, bounded = _saturated(0.0), _saturated(0.01)
    before = _mean_abs_pre_tanh(plain)
    assert before == pytest.approx(_mean_abs_pre_tanh(bounded)) and before > 19
    for m in (plain, bounded):
        np.random.seed(5)
        m.train(100, 64)
    assert abs(_mean_abs_pre_tanh(plain) - before) < 1e-3
    assert _mean_abs_pre_tanh(bounded) < before - 0.05


def test_the_written_out_pre_tanh_penalty_is_the_autograd_paths():
    """The penalty's gradient written out (``2 penalty pre / n`` added at the pre-tanh output) against autograd's
    on ``-mean Q + penalty * mean(pre ** 2)``: the same step within float32 rounding of a sum taken in another
    order (not bit for bit: autograd accumulates the two branches' gradients itself)."""
    configure_torch(compose([]).compute)
    manual, autograd = _saturated(0.5), _saturated(0.5, manual=False)
    with torch.no_grad():  # out of saturation, so both terms of the gradient count
        for m in (manual, autograd):
            m.actor.mu[-2].bias.fill_(0.5)
    start = {k: v.clone() for k, v in manual.policy.state_dict().items()}
    for m in (manual, autograd):
        np.random.seed(5)
        m.train(20, 64)
    a, b = manual.policy.state_dict(), autograd.policy.state_dict()
    assert max((a[k] - start[k]).abs().max().item() for k in a if k.startswith("actor.")) > 1e-3
    for k in a:
        assert torch.allclose(a[k], b[k], atol=1e-5), k


def test_the_pre_tanh_penalty_needs_the_lean_update():
    m = _saturated(0.01)
    m.lean_update = False
    with pytest.raises(UserError, match="pre_tanh_penalty needs the lean update"):
        m.train(1, 64)
