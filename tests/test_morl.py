"""Phase 2: RFPB, HDDPG, the explorer, the protocol and `gim morl run`."""

import json
import os
import signal
import subprocess
import time

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import torch

from gim.config import PAPER_TEST_PREFERENCES, compose
from gim.envs import make_env
from gim.errors import UserError
from gim.morl.explorer import PreferenceExplorer, candidate_preferences
from gim.morl.hddpg import HDDPG, SkillExecution, decode_skill
from gim.morl.methods.base import EpisodeRecorder
from gim.morl.protocol import preference_schedule, run_protocol
from gim.morl.rfpb import PolicyStore, Steppingstone, bootstrap, fuzzy_membership, memberships, robustness
from gim.skills.rewards import SKILL_NAMES

from conftest import GIM_CLI, constant_library, gim_in_process, run_sweep

LOW, MED, HIGH = 0, 1, 2


def test_fuzzy_membership_on_hand_computed_preferences():
    np.testing.assert_allclose(memberships(0.66), [0.0, 0.68, 0.32])
    np.testing.assert_allclose(memberships(0.34), [0.32, 0.68, 0.0])
    np.testing.assert_allclose(memberships(0.0), [1.0, 0.0, 0.0])
    assert fuzzy_membership([0.66, 0.34]) == (MED, MED)
    assert fuzzy_membership([0.33, 0.67]) == (MED, MED)  # 0.33: low 0.34 < medium 0.66
    assert fuzzy_membership([0.88, 0.12]) == (HIGH, LOW)
    assert fuzzy_membership([0.1, 0.9]) == (LOW, HIGH)
    store = PolicyStore(2)
    assert store.order == [(LOW, HIGH), (MED, MED), (HIGH, LOW)]
    assert store.neighbours((MED, MED)) == ((LOW, HIGH), (HIGH, LOW))
    assert store.neighbours((LOW, HIGH)) == (None, (MED, MED))


def test_robustness_on_a_hand_computed_window():
    assert robustness([1.0, 2.0, 3.0, 4.0], kappa=1.0) == pytest.approx(2.5 - np.sqrt(1.25))
    assert robustness([5.0, 5.0], kappa=2.0) == 5.0
    s = Steppingstone({}, returns=[100.0] + [1.0, 3.0] * 10, window=20)
    assert s.beta == pytest.approx(1.0)  # the window keeps the last 20 returns only: mean 2, std 1


def _pi(tag, returns):
    return Steppingstone({"tag": torch.tensor([tag])}, returns=list(returns))


def test_algorithm_1_own_region_is_loaded():
    store = PolicyStore(2)
    own = _pi(1, [5, 5])
    store.policies[(MED, MED)] = own
    assert bootstrap(store, [0.6, 0.4], None, None) is own


def test_algorithm_1_both_neighbours_the_higher_beta_wins():
    store = PolicyStore(2)
    store.policies[(LOW, HIGH)] = _pi(1, [10, 0])  # beta 0
    store.policies[(HIGH, LOW)] = better = _pi(2, [4, 4])  # beta 4
    assert bootstrap(store, [0.5, 0.5], None, None) is better


def test_algorithm_1_one_neighbour_is_taken():
    store = PolicyStore(2)
    store.policies[(HIGH, LOW)] = only = _pi(2, [1, 1])
    assert bootstrap(store, [0.5, 0.5], None, None) is only


def test_algorithm_1_no_neighbour_starts_afresh_and_stores_the_outgoing():
    store = PolicyStore(2)
    out = _pi(3, [2, 2])
    assert bootstrap(store, [0.1, 0.9], [0.9, 0.1], out) is None  # (high, low) is no neighbour of (low, high)
    assert store.policies == {(HIGH, LOW): out}
    # the outgoing replaces a stored policy only with a higher beta
    worse = _pi(4, [0, 1])
    bootstrap(store, [0.1, 0.9], [0.95, 0.05], worse)
    assert store.policies[(HIGH, LOW)] is out
    best = _pi(5, [9, 9])
    bootstrap(store, [0.1, 0.9], [0.95, 0.05], best)
    assert store.policies[(HIGH, LOW)] is best


def test_decoding_maps_ends_and_midpoints_to_the_right_skill():
    assert decode_skill(-1.0, 10) == 0 and decode_skill(1.0, 10) == 9
    for i in range(10):
        assert decode_skill(-1.0 + 0.2 * i + 0.1, 10) == i
    assert decode_skill(0.0, 10) == 5 and decode_skill(-1e-9, 10) == 4
    assert decode_skill(5.0, 4) == 3


def test_skill_execution_runs_the_chosen_skill_for_skill_steps(tmp_path):
    lib = constant_library(tmp_path)
    base = gym.make("gim/TreasureSearch-v0", disable_env_checker=True)
    rec = EpisodeRecorder(base)
    env = SkillExecution(rec, lib, np.array([0.5, 0.5]), skill_steps=5, gamma=0.9)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.array([0.5]))  # interval 7 of 10
    assert info["skill"] == 7 and info["skill_steps"] == 5 and base.unwrapped.t == 5
    force = (-0.9 + 0.2 * 7 + 1) / 2
    assert base.unwrapped.robot.controls.force_left == pytest.approx(force, abs=1e-6)
    discounted = sum(0.9**i * 0.5 * -1.0 for i in range(5))  # -1 time penalty each step, w1 = 0.5
    if info["vector_reward"][1] == 0:
        assert reward == pytest.approx(discounted)
    base.close()


def test_hddpg_learns_with_callbacks_progress_bar_and_round_trips(tmp_path):
    from stable_baselines3.common.callbacks import StopTrainingOnMaxEpisodes

    lib = constant_library(tmp_path)
    env = gym.make("gim/TreasureSearch-v0", disable_env_checker=True)
    model = HDDPG(
        "MlpPolicy",
        env,
        skill_library=lib,
        skill_steps=5,
        gamma=0.99,
        learning_starts=10,
        policy_kwargs={"net_arch": [16, 16]},
        seed=0,
        device="cpu",
        buffer_size=1000,
    )
    assert model.gamma == pytest.approx(0.99**5) and model.action_space.shape == (1,)
    model.learn(total_timesteps=10**6, callback=StopTrainingOnMaxEpisodes(1), progress_bar=True)
    assert 1 <= model.num_timesteps <= 30  # one episode of at most 150 / 5 skill choices
    model.save(tmp_path / "h.zip")
    loaded = HDDPG.load(tmp_path / "h.zip", env=SkillExecution(env, lib, np.array([0.5, 0.5]), 5, 0.99))
    obs = np.random.default_rng(0).uniform(0, 1, (3, 144)).astype(np.float32)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    assert loaded.skill_steps == 5 and loaded.gamma == pytest.approx(0.99**5)
    env.close()


def test_explorer_candidates_and_learning_progress():
    prefs = candidate_preferences()
    assert prefs.shape == (11, 2) and prefs[3].tolist() == [0.3, 0.7]
    ex = PreferenceExplorer(seed=0)
    arm, pref = ex.choose_preference()
    info = ex.observe(arm, [1.0, 3.0])
    assert set(info) == {"intrinsic_reward", "predictor_accuracy"} and ex.latest[arm] == 0.5


def test_the_test_schedule_is_the_paper_table_in_order():
    cfg = compose([])
    prefs = preference_schedule(cfg, 2)
    assert [p.tolist() for p in prefs] == PAPER_TEST_PREFERENCES
    assert [p[0] for p in prefs] == [0.66, 0.33, 0.28, 0.54, 0.68, 0.44, 0.88, 0.65, 0.48, 0.71]


@pytest.mark.parametrize(
    "override, message",
    [
        (
            "method=nsga",
            "gim: error: unknown method 'nsga'; valid choices: capql, gim_morl, gim_morl_drift, im_morl, ols, oracle, "
            "random_actions, random_skills, tlo",
        ),
        (
            "protocol.test_preferences=[[0.5,0.6]]",
            "gim: error: test preference 1 [0.5, 0.6] must be non-negative and sum to 1 (sums to 1.1)",
        ),
        (
            "protocol.test_preferences=[[0.2,0.3,0.5]]",
            "gim: error: test preference 1 [0.2, 0.3, 0.5] has 3 weights; scenario 'ts' has 2 objectives",
        ),
        ("env.camera.format=image", "gim: error: skill library spaces (observation 144, action 4) do not match"),
        (
            "protocol.train_episodes=5",
            "gim: error: 5 training blocks (5 episodes / 1 per block) are too few: the preference explorer has 3 "
            "candidate preferences and needs at least 6 blocks",
        ),
    ],
)
def test_bad_morl_input_is_one_line_exit_2_and_leaves_nothing(tmp_path, override, message):
    constant_library(tmp_path)
    runs = tmp_path / "runs"
    args = ["morl", "run", "scenario=ts", "method=gim_morl", f"skills={tmp_path / 'lib'}", f"runs_dir={runs}", override]
    # the command as a user runs it, a fresh process and its whole stderr: an early refusal (before the method's
    # imports) and a late one (the library loaded); the other late ones in this process
    if override.startswith(("method=", "env.camera.")):
        out = subprocess.run(
            [*GIM_CLI, *args], capture_output=True, text=True, env=dict(os.environ, MLFLOW_TRACKING_URI="")
        )
    else:
        out = gim_in_process(*args, env={"MLFLOW_TRACKING_URI": ""})
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message)
    assert not runs.exists()  # no run folder, no MLflow store


def test_gim_morl_without_a_library_says_how_to_make_one(tmp_path):
    with pytest.raises(UserError, match="no skill library under .*; make one with 'gim skills train'"):
        run_protocol(compose(["method=gim_morl", f"runs_dir={tmp_path}"]))


# TS is run by test_fair_comparison (every method, non-stationary) and, stationary, by GIM-MORL's skill-choice test
# and IM-MORL's resume and signal tests; here the other two scenarios, each method in both groups
@pytest.mark.parametrize(
    "method, scenario, stationary",
    [
        ("gim_morl", "sar", False),
        ("gim_morl", "rg", True),
        ("im_morl", "sar", True),
        ("im_morl", "rg", False),
    ],
)
def test_smoke_protocol_finishes_everywhere(tmp_path, monkeypatch, scenario, stationary, method):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    constant_library(tmp_path)
    cfg = compose(
        [
            f"scenario={scenario}",
            f"stationary={str(stationary).lower()}",
            f"method={method}",
            f"skills={tmp_path / 'lib'}",
            f"runs_dir={tmp_path}",
        ]
    )
    s = run_protocol(cfg, progress=False)
    assert len(s["median_scalarised"]) == 10
    assert s["sum_of_median_rewards"] == pytest.approx(sum(s["median_scalarised"]))
    group = "stationary" if stationary else "nonstationary"
    out = tmp_path / "morl" / scenario / group / method / "seed0"
    import pandas as pd

    df = pd.read_csv(out / "episodes.csv")
    assert (df.phase == "test").sum() == 10 and (df.phase == "train").sum() == 6 == s["train_episodes_used"]
    assert df[df.phase == "test"].w1.tolist() == [p[0] for p in PAPER_TEST_PREFERENCES]
    np.testing.assert_allclose(df.scalarised, df.w1 * df.return1 + df.w2 * df.return2)
    manifest = json.loads((out / "coverage_set" / "manifest.json").read_text())
    assert manifest["method"] == method and all("region" in m for m in manifest["members"])


def _morl(runs, *extra, kill_after_block=None):
    cmd = [
        *GIM_CLI,
        "morl",
        "run",
        "scenario=ts",
        "method=im_morl",
        "seed=2",
        f"runs_dir={runs}",
        "protocol.train_episodes=6",
        *extra,
    ]
    env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{runs}/mlflow.db")
    if kill_after_block is None:
        return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    state = runs / "morl" / "ts" / "stationary" / "im_morl" / "seed2" / "checkpoint" / "state.json"
    deadline = time.time() + 240
    while time.time() < deadline:
        try:
            if json.loads(state.read_text())["blocks_done"] >= kill_after_block:
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def test_a_killed_morl_run_resumes_to_the_same_results(tmp_path):
    whole = _morl(tmp_path / "whole")
    assert whole.returncode == 0, whole.stderr
    _morl(tmp_path / "killed", kill_after_block=4)
    run = tmp_path / "killed" / "morl" / "ts" / "stationary" / "im_morl" / "seed2"
    assert not (run / "summary.json").exists()
    resumed = _morl(tmp_path / "killed")
    assert resumed.returncode == 0 and "resuming" in resumed.stderr
    ref = tmp_path / "whole" / "morl" / "ts" / "stationary" / "im_morl" / "seed2"
    assert (ref / "episodes.csv").read_text() == (run / "episodes.csv").read_text()
    a, b = json.loads((ref / "summary.json").read_text()), json.loads((run / "summary.json").read_text())
    assert a.pop("mlflow_run_id") != b.pop("mlflow_run_id")  # two stores, two runs; every result the same
    assert a == b


def test_a_killed_run_acting_by_its_critic_resumes_to_the_same_results(tmp_path):
    # the candidates' choice (method.acting=critic) keeps no state of its own beyond the model and the noise, which
    # the checkpoint holds: a resumed run serves and records what the whole one did, its critic-acting metric too
    whole = _morl(tmp_path / "whole", "method.acting=critic")
    assert whole.returncode == 0, whole.stderr
    _morl(tmp_path / "killed", "method.acting=critic", kill_after_block=4)
    run = tmp_path / "killed" / "morl" / "ts" / "stationary" / "im_morl" / "seed2"
    assert not (run / "summary.json").exists()
    resumed = _morl(tmp_path / "killed", "method.acting=critic")
    assert resumed.returncode == 0 and "resuming" in resumed.stderr
    ref = tmp_path / "whole" / "morl" / "ts" / "stationary" / "im_morl" / "seed2"
    assert (ref / "episodes.csv").read_text() == (run / "episodes.csv").read_text()
    a, b = json.loads((ref / "summary.json").read_text()), json.loads((run / "summary.json").read_text())
    assert a.pop("mlflow_run_id") != b.pop("mlflow_run_id")
    assert a["rules"]["atomic_acting"] == "critic" and "atomic_actor_beaten" in a["method_metrics"]
    assert a == b


def test_a_morl_sweep_of_two_seeds_records_two_children_under_one_parent(tmp_path):
    # a floor plays only the test phase: the launcher's mechanics at a few seconds a job
    args = ("morl", "run", "-m", "seed=0,1", "method=random_actions", "scenario=ts", "hydra/launcher=joblib")
    parents, children = run_sweep(tmp_path, *args)
    assert len(parents) == 1 and parents[0].info.run_name == "morl-sweep"
    assert sorted(c.data.params["seed"] for c in children) == ["0", "1"]
    assert {c.data.tags["mlflow.parentRunId"] for c in children} == {parents[0].info.run_id}
    assert all("sum_of_median_rewards" in c.data.metrics for c in children)


def test_an_exact_tie_snaps_to_an_ordered_region():
    store = PolicyStore(2)
    assert fuzzy_membership([0.25, 0.75]) == (LOW, MED)  # ties broken towards the lower set
    assert store.region_of([0.25, 0.75]) in store.order


def test_a_new_preference_in_the_outgoing_policys_region_keeps_that_policy():
    store = PolicyStore(2)
    out = _pi(1, [3, 3])
    assert bootstrap(store, [0.6, 0.4], [0.5, 0.5], out) is out


def test_a_submitit_local_sweep_records_both_runs(tmp_path):
    args = ("morl", "run", "-m", "seed=0,1", "method=random_actions", "scenario=rg", "hydra/launcher=submitit_local")
    _, children = run_sweep(tmp_path, *args, timeout=400)
    for seed in (0, 1):
        assert (tmp_path / "morl" / "rg" / "stationary" / "random_actions" / f"seed{seed}" / "summary.json").is_file()
    assert sorted(c.data.params["seed"] for c in children) == ["0", "1"]


def test_the_shipped_cluster_launcher_is_submitit_slurm():
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from gim.config import config_dir, register_configs

    register_configs()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        cfg = hydra_compose("config", overrides=["hydra/launcher=cluster"], return_hydra_config=True)
    GlobalHydra.instance().clear()
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert launcher.cpus_per_task == 1 and launcher.timeout_min == 240


def test_random_skill_picking_trains_nothing_and_serves_every_preference(tmp_path, monkeypatch):
    import pandas as pd

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    constant_library(tmp_path)
    s = run_protocol(
        compose(["method=random_skills", f"skills={tmp_path / 'lib'}", f"runs_dir={tmp_path}"]), progress=False
    )
    df = pd.read_csv(tmp_path / "morl" / "ts" / "stationary" / "random_skills" / "seed0" / "episodes.csv")
    assert (df.phase == "train").sum() == 0 and (df.phase == "test").sum() == 10
    assert s["sum_of_median_rewards"] == pytest.approx(df.scalarised.sum())  # one episode per preference


def test_the_relabelling_buffer_scalarises_with_the_preference_served_now(tmp_path):
    from gim.morl.replay import RelabellingReplayBuffer

    obs, act = gym.spaces.Box(-1, 1, (3,)), gym.spaces.Box(-1, 1, (1,))
    buf = RelabellingReplayBuffer(10, obs, act, device="cpu", n_objectives=2)
    vectors = [np.array([-1.0, 0.0]), np.array([-2.0, 8.2]), np.array([-0.5, 23.7])]
    for i, v in enumerate(vectors):
        o = np.full((1, 3), i, dtype=np.float32)
        buf.add(o, o + 1, np.zeros((1, 1)), np.array([99.0]), np.array([False]), [{"vector_reward": v}])
    buf.preference = np.array([0.25, 0.75])
    data = buf._get_samples(np.array([0, 1, 2]))
    np.testing.assert_allclose(data.rewards.numpy().ravel(), [-0.25, 5.65, 17.65], rtol=1e-6)
    buf.preference = np.array([1.0, 0.0])  # the same transitions under another preference
    np.testing.assert_allclose(buf._get_samples(np.array([1])).rewards.numpy().ravel(), [-2.0])
    buf.save_arrays(tmp_path / "replay.npz")
    again = RelabellingReplayBuffer(10, obs, act, device="cpu", n_objectives=2)
    again.load_arrays(tmp_path / "replay.npz")
    assert again.size() == 3 and again.pos == 3
    np.testing.assert_array_equal(again.vector_rewards[:3, 0], np.stack(vectors).astype(np.float32))
    np.testing.assert_array_equal(again.observations[:3], buf.observations[:3])


def test_phase_2_learners_act_with_their_policy_before_learning_starts():
    from stable_baselines3 import DDPG

    from gim.ddpg import PolicyDDPG

    def actions(cls):
        env = gym.make("Pendulum-v1")
        model = cls("MlpPolicy", env, learning_starts=1000, seed=0, device="cpu", policy_kwargs={"net_arch": [8]})
        model.learn(30)
        n = model.replay_buffer.size()
        stored = model.replay_buffer.actions[:n, 0]
        own = model.policy.scale_action(model.predict(model.replay_buffer.observations[:n, 0], deterministic=True)[0])
        return stored, own

    stored, own = actions(PolicyDDPG)  # no action noise: every stored action is the actor's
    np.testing.assert_allclose(stored, own, atol=1e-6)
    stored, own = actions(DDPG)  # SB3's warm-up: uniform random actions
    assert not np.allclose(stored, own, atol=1e-3)


def test_the_skill_critic_learns_the_best_skill_and_the_actor_follows_it(tmp_path):
    """HDDPG with a critic over the skills: the TD target's max over skills, the actor regressed onto the best."""
    import torch

    from gim.ddpg import quiet_logger
    from gim.morl.hddpg import SkillCriticHDDPG, SkillExecution, decode_skill, skill_index

    lib = constant_library(tmp_path)
    env = SkillExecution(make_env(compose(["scenario=ts"])), lib, np.array([0.5, 0.5]), 5, 0.99)
    model = SkillCriticHDDPG(
        "MlpPolicy", env, policy_kwargs={"net_arch": [32]}, learning_starts=0, batch_size=32, seed=0, device="cpu"
    )
    model.set_logger(quiet_logger())
    assert model.critic.n_skills == 10 and model.critic.q_all(torch.zeros(2, 144)).shape == (2, 10)
    a = torch.tensor([[-1.0], [-0.85], [0.05], [1.0]])
    assert skill_index(a, 10).flatten().tolist() == [decode_skill(float(v), 10) for v in a.flatten()]
    # one-step episodes from one state: skill 3 pays 1, every other skill 0
    obs = np.zeros(144, dtype=np.float32)
    rng = np.random.default_rng(0)
    for _ in range(400):
        act = rng.uniform(-1, 1, size=1).astype(np.float32)
        r = 1.0 if decode_skill(float(act[0]), 10) == 3 else 0.0
        model.replay_buffer.add(obs, obs, act, np.array([r]), np.array([True]), [{}])
    model.train(gradient_steps=400, batch_size=32)
    q = model.critic.q_all(torch.as_tensor(obs).unsqueeze(0))[0].detach().numpy()
    assert int(np.argmax(q)) == 3 and q[3] == pytest.approx(1.0, abs=0.15)
    chosen = model.actor(torch.as_tensor(obs).unsqueeze(0)).item()
    assert decode_skill(chosen, 10) == 3 and abs(chosen) < 0.95  # inside the line: the tanh is not saturated
    env.close()


def test_hddpg_acting_by_its_critic_chooses_the_critics_best_skill(tmp_path):
    """``acting="critic"``: the centre of the critic's best skill's interval, plus the noise in training, without
    it when served; a member rebuilt from the policy's critic weights chooses the same."""
    from gim.ddpg import deterministic_actor, quiet_logger
    from gim.morl.hddpg import SkillCriticHDDPG
    from gim.morl.playback import CriticsChoice, actor_from_params, mu_from_params

    lib = constant_library(tmp_path)
    env = SkillExecution(make_env(compose(["scenario=ts"])), lib, np.array([0.5, 0.5]), 5, 0.99)
    model = SkillCriticHDDPG(
        "MlpPolicy", env, policy_kwargs={"net_arch": [32]}, learning_starts=0, batch_size=32, seed=0, device="cpu",
        acting="critic",
    )  # fmt: skip
    model.set_logger(quiet_logger())
    obs = np.zeros(144, dtype=np.float32)
    with torch.no_grad():  # the critic's output: skill 6 best everywhere; the actor points at skill 0
        model.critic.qf0[-1].bias.copy_(torch.arange(10.0) == 6)
        model.critic.qf0[-1].weight.zero_()
        model.actor.mu[-2].bias.fill_(-5.0)
        model.actor.mu[-2].weight.zero_()
    model._last_obs = obs.reshape(1, -1)
    centre = -1 + (2 * 6 + 1) / 10  # 0.3
    action, buffer_action = model._sample_action(0, None, 1)
    assert action.shape == (1, 1) and action[0, 0] == pytest.approx(centre) and buffer_action[0, 0] == action[0, 0]
    assert deterministic_actor(model)(obs)[0] == pytest.approx(centre)
    assert decode_skill(float(deterministic_actor(model)(obs)[0]), 10) == 6
    assert model.predict(obs)[0] == pytest.approx([centre])  # SB3's interface: one observation, one action
    assert model.predict(np.stack([obs, obs]))[0].shape == (2, 1)
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    noise = OrnsteinUhlenbeckActionNoise(np.zeros(1), np.full(1, 0.1))
    noisy = [model._sample_action(0, noise, 1)[0][0, 0] for _ in range(50)]
    assert len(set(noisy)) == 50 and all(-1 <= a <= 1 for a in noisy)  # OU noise around 0.3
    assert model.actor_follows_critic(np.stack([obs, obs + 1])) == 0.0  # the actor's skill 0 is not the critic's 6
    assert np.isnan(model.actor_follows_critic(np.zeros((0, 144))))
    member = actor_from_params({k: v for k, v in model.policy.state_dict().items() if k.startswith("critic.qf0.")})
    assert isinstance(member, CriticsChoice) and member.n_skills == 10
    assert member(torch.as_tensor(obs).unsqueeze(0)).item() == pytest.approx(centre)
    both = model.policy.state_dict()  # actor and critic: the member acts by the critic, mu_from_params is the actor
    assert isinstance(actor_from_params(both), CriticsChoice)
    assert decode_skill(float(mu_from_params(both)(torch.as_tensor(obs).unsqueeze(0)).item()), 10) == 0
    model.acting = "actor"  # the actor's output again: skill 0
    assert decode_skill(float(deterministic_actor(model)(obs)[0]), 10) == 0
    assert decode_skill(float(model.predict(obs, deterministic=True)[0][0]), 10) == 0
    with pytest.raises(ValueError, match="acting must be"):
        SkillCriticHDDPG("MlpPolicy", env, acting="random")
    env.close()


def test_gim_morl_acting_by_its_critic_keeps_its_critic_in_the_coverage_set(tmp_path, monkeypatch):
    from gim.morl.coverage_set import CoverageSetAgent
    from gim.morl.playback import actor_from_params

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    lib = constant_library(tmp_path)
    cfg = compose(
        ["method=gim_morl", "method.acting=critic", "method.skill_order=paper", f"skills={tmp_path / 'lib'}",
         f"runs_dir={tmp_path}"]
    )  # fmt: skip
    summary = run_protocol(cfg, progress=False)
    assert summary["rules"]["hddpg_acting"] == "critic"
    assert 0 <= summary["method_metrics"]["hddpg_actor_follows_critic"] <= 1
    folder = tmp_path / "morl" / "ts" / "stationary" / "gim_morl" / "seed0"
    agent = CoverageSetAgent(folder)
    w = np.asarray(agent.run.test_preferences[0])
    member = agent.member(w)
    assert any(k.startswith("critic.qf0.") for k in member.params)
    env = agent.env()
    obs, _ = env.reset(seed=0)
    q = actor_from_params(member.params).q(torch.as_tensor(obs).reshape(1, -1))
    best = int(q.argmax())  # the paper's line: interval j is library skill j
    np.testing.assert_allclose(agent.eval(obs, w), lib.act(best, obs))
    env.close()


def test_gim_morl_counts_its_skill_choices_on_its_skill_line(tmp_path, monkeypatch):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    constant_library(tmp_path)
    cfg = compose(["method=gim_morl", "method.critic=skills", f"skills={tmp_path / 'lib'}", f"runs_dir={tmp_path}"])
    summary = run_protocol(cfg, progress=False)
    folder = tmp_path / "morl" / "ts" / "stationary" / "gim_morl" / "seed0"
    choices = json.loads((folder / "skill_choices.json").read_text())
    assert choices["line"] == list(SKILL_NAMES)
    df = pd.read_csv(folder / "episodes.csv")
    for phase in ("train", "test"):  # a decision per skill of 5 control steps, the last one maybe shorter
        assert sum(choices[phase].values()) == sum(-(-n // 5) for n in df[df.phase == phase].length)
    assert 0 <= summary["method_metrics"]["hddpg_pre_tanh_abs_mean"] < 3


def test_a_run_resumed_under_another_mlflow_store_says_so_and_links_a_new_run(tmp_path):
    """A checkpoint names an MLflow run the new store does not hold: one line, a new run tagged with the old id,
    and the same results (the run folder's checkpoint holds every block, so only the records are written again)."""
    import json
    import os
    import subprocess

    import mlflow

    from conftest import GIM_CLI

    args = [*GIM_CLI, "morl", "run", "method=random_actions", f"runs_dir={tmp_path}/runs"]
    first = subprocess.run(
        args, capture_output=True, text=True, env=dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp_path}/a.db")
    )
    assert first.returncode == 0, first.stderr
    out = tmp_path / "runs" / "morl" / "ts" / "stationary" / "random_actions" / "seed0"
    before = json.loads((out / "summary.json").read_text())
    (out / "summary.json").unlink()  # as if killed just before the run was marked finished
    again = subprocess.run(
        args, capture_output=True, text=True, env=dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp_path}/b.db")
    )
    assert again.returncode == 0, again.stderr
    line = next(x for x in again.stderr.splitlines() if x.startswith("MLflow run "))
    assert f"MLflow run {before['mlflow_run_id']} is not in the store at sqlite:///{tmp_path}/b.db" in line
    after = json.loads((out / "summary.json").read_text())
    assert after["median_scalarised"] == before["median_scalarised"]
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/b.db")
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    assert run.data.tags["gim.resumed_from"] == before["mlflow_run_id"] and run.info.status == "FINISHED"
    assert after["mlflow_run_id"] == run.info.run_id
