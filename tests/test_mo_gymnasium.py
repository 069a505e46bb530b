"""The envs as a MO-Gymnasium user expects them: registered by ``import gim``, ``reward_dim``, its wrappers."""

import subprocess
import sys

import gymnasium as gym
import mo_gymnasium as mo_gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import (
    LinearReward,
    MOClipReward,
    MOMaxAndSkipObservation,
    MONormalizeReward,
    MORecordEpisodeStatistics,
)

import gim.envs  # noqa: F401  (registers the ids)
from gim.envs import env_ids

SCENARIO_IDS = [env_ids()[s] for s in ("sar", "ts", "rg")]


def _py(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_import_gim_envs_or_register_gives_the_ids_and_the_cli_stays_light():
    make = "e = gym.make('gim/TreasureSearch-v0', disable_env_checker=True); print(e.unwrapped.reward_dim)"
    assert _py(f"import gim.envs\nimport gymnasium as gym\n{make}") == "2"
    assert _py(f"import gymnasium as gym\nimport gim\ngim.register()\n{make}") == "2"
    # Gymnasium's own "module:id" form imports the module first
    assert _py("import gymnasium as gym\nprint(gym.make('gim.envs:gim/TreasureSearch-v0').unwrapped.reward_dim)") == "2"
    # `gim --help` imports neither Gymnasium nor torch
    assert _py("import sys, gim.cli; print('gymnasium' in sys.modules, 'torch' in sys.modules)") == "False False"


@pytest.mark.parametrize("env_id", list(env_ids().values()))
def test_every_env_has_reward_dim_and_mo_gymnasium_makes_it(env_id):
    env = mo_gym.make(env_id, disable_env_checker=True)
    u = env.unwrapped
    assert u.reward_dim == u.reward_space.shape[0] == (0 if env_id == "gim-skills/Arena-v0" else 2)
    env.close()


def test_every_id_in_the_gim_namespace_is_multi_objective():
    """Iterating over ``gim/*`` gives multi-objective envs only; the skill arena has a namespace of its own."""
    import gymnasium as gym

    ids = [i for i in gym.registry if i.startswith("gim/")]
    assert {"gim/SearchRescue-v0", "gim/TreasureSearch-v0", "gim/ResourceGathering-v0"} <= set(ids)
    for env_id in ids:
        env = gym.make(env_id, disable_env_checker=True)
        assert env.unwrapped.reward_dim >= 1, env_id
        env.close()
    assert "gim-skills/Arena-v0" in gym.registry


def _episode(env, steps=None, seed=0):
    env.reset(seed=seed)
    rewards, infos = [], []
    rng = np.random.default_rng(seed)
    for _ in range(steps or 10**6):
        _, r, term, trunc, info = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        rewards.append(np.asarray(r, dtype=np.float64))
        infos.append(info)
        if term or trunc:
            break
    return rewards, infos


@pytest.mark.parametrize("env_id", SCENARIO_IDS)
def test_linear_reward_is_the_weighted_vector(env_id):
    env = LinearReward(gym.make(env_id, disable_env_checker=True), weight=np.array([0.3, 0.7]))
    rewards, infos = _episode(env, steps=40)
    for r, info in zip(rewards, infos, strict=True):
        assert r.shape == () and r == pytest.approx(np.dot([0.3, 0.7], info["vector_reward"]), rel=1e-6)
    env.close()


@pytest.mark.parametrize("env_id", SCENARIO_IDS)
def test_record_episode_statistics_sums_the_vector_return(env_id):
    env = MORecordEpisodeStatistics(gym.make(env_id, disable_env_checker=True), gamma=1.0)
    rewards, infos = _episode(env)
    stats = infos[-1]["episode"]
    assert stats["l"] == len(rewards) <= 150
    np.testing.assert_allclose(stats["r"], np.sum(rewards, axis=0), rtol=1e-5)
    env.close()


@pytest.mark.parametrize("env_id", SCENARIO_IDS)
def test_normalize_reward_scales_one_component_only(env_id):
    raw = gym.make(env_id, disable_env_checker=True)
    env = MONormalizeReward(gym.make(env_id, disable_env_checker=True), idx=0)
    a, _ = _episode(raw, steps=30)
    b, _ = _episode(env, steps=30)
    a, b = np.array(a), np.array(b)
    np.testing.assert_array_equal(a[:, 1], b[:, 1])  # the other objective untouched
    assert np.isfinite(b).all() and b.shape == (30, 2)
    raw.close()
    env.close()


@pytest.mark.parametrize("env_id", SCENARIO_IDS)
def test_clip_reward_bounds_one_component(env_id):
    env = MOClipReward(gym.make(env_id, disable_env_checker=True), idx=0, min_r=-0.5, max_r=0.5)
    rewards, _ = _episode(env, steps=30)
    first = np.array(rewards)[:, 0]
    assert (first >= -0.5).all() and (first <= 0.5).all()
    env.close()


@pytest.mark.parametrize("env_id", SCENARIO_IDS)
def test_max_and_skip_sums_the_skipped_vectors(env_id):
    raw = gym.make(env_id, disable_env_checker=True)
    env = MOMaxAndSkipObservation(gym.make(env_id, disable_env_checker=True), skip=2)
    raw.reset(seed=0)
    env.reset(seed=0)
    acts = np.random.default_rng(1).uniform(-1, 1, (10, 4)).astype(np.float32)
    for k in range(5):
        r1 = raw.step(acts[2 * k])[1]
        r2 = raw.step(acts[2 * k])[1]  # the wrapper repeats its action
        obs, r, *_ = env.step(acts[2 * k])
        np.testing.assert_allclose(r, r1 + r2, rtol=1e-6)
        assert obs.shape == (144,)
    raw.close()
    env.close()


@pytest.mark.parametrize("asynchronous", [False, True])
def test_vectorised_envs_carry_the_reward_vector(asynchronous):
    from mo_gymnasium.wrappers.vector import MOAsyncVectorEnv, MOSyncVectorEnv

    kind = MOAsyncVectorEnv if asynchronous else MOSyncVectorEnv
    envs = kind([lambda: gym.make("gim/TreasureSearch-v0", layout_seed=3, disable_env_checker=True)] * 2)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 144)
    obs, r, term, trunc, _ = envs.step(np.zeros((2, 4), dtype=np.float32))
    assert r.shape == (2, 2) and (r[:, 0] == -1.0).all()  # the time penalty of one step, in both envs
    envs.close()


def test_make_vec_through_the_registered_vector_entry_point():
    envs = gym.make_vec("gim/ResourceGathering-v0", num_envs=3, vectorization_mode="vector_entry_point")
    obs, _ = envs.reset(seed=0)
    _, r, *_ = envs.step(np.zeros((3, 4), dtype=np.float32))
    assert obs.shape == (3, 144) and r.shape == (3, 2)
    envs.close()


def test_gymnasiums_own_vector_envs_cannot_hold_a_reward_vector():
    """An upstream limit for every multi-objective env (the README says to use the entry point above)."""
    envs = gym.make_vec("gim/TreasureSearch-v0", num_envs=2, vectorization_mode="sync")
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="sequence"):
        envs.step(np.zeros((2, 4), dtype=np.float32))
    envs.close()
