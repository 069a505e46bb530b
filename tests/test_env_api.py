"""Gymnasium API of every registered id, and the two camera backends."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gim.envs  # noqa: F401  (registers the ids)
from gim.envs import env_ids
from gim.envs.camera import class_grey
from gim.envs.sim import NO_CLASS, OBJECT_CLASSES
from gim.envs.wrappers import LinearScalarisation, scalarise

from conftest import SearchRescueEnv


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")
@pytest.mark.parametrize("env_id", list(env_ids().values()))
def test_check_env_passes_on_every_id(env_id):
    env = gym.make(env_id, layout_seed=1, disable_env_checker=True)
    n = env.unwrapped.reward_space.shape[0]
    wrapped = LinearScalarisation(env, np.full(n, 1.0 / max(n, 1)))
    check_env(wrapped, skip_render_check=True)
    obs, _ = wrapped.reset(seed=0)
    assert obs.shape == (16 + 128,) and obs.dtype == np.float32
    _, r, *_ = env.step(env.action_space.sample())
    assert r.dtype == np.float32 and r.shape == (n,)
    env.close()


def test_every_env_has_the_same_observation_and_action_space():
    spaces = set()
    for env_id in env_ids().values():
        env = gym.make(env_id, disable_env_checker=True)
        spaces.add((env.observation_space.shape, env.action_space.shape))
        env.close()
    assert spaces == {((144,), (4,))}


def test_image_format_is_the_paper_64_by_64_picture():
    env = gym.make("gim/TreasureSearch-v0", obs_format="image", disable_env_checker=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (16 + 4096,)
    img = obs[16:].reshape(64, 64)
    assert set(np.unique(img[40:, 0])) <= set(np.round(class_grey(np.arange(9)), 6)) | {np.float32(0.1)}
    env.close()


def test_scalarise_is_the_dot_product():
    assert scalarise(np.array([3.0, -5.0]), np.array([0.66, 0.34])) == pytest.approx(0.28)


def _classes(env):
    return env.last_frame.cls.copy()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_raycast_and_tiny_agree_on_the_class_of_each_column(seed):
    ray = SearchRescueEnv(layout_seed=seed, camera_backend="raycast", obs_format="image")
    tiny = SearchRescueEnv(layout_seed=seed, camera_backend="tiny", obs_format="image")
    rng = np.random.default_rng(seed)
    agree = total = 0
    for _ in range(6):
        ray.reset(seed=seed)
        pose = ray.scenario.start_pose(rng, ray)
        pose = (pose[0] + rng.uniform(0, 3), pose[1] + rng.uniform(0, 3), rng.uniform(-np.pi, np.pi))
        ray.reset(options={"pose": pose})
        tiny.reset(options={"pose": pose})
        a, b = _classes(ray), _classes(tiny)
        agree += int((a == b).sum())
        total += a.size
        # the whole pictures agree as well, pixel by pixel, in most places
        assert (np.abs(ray.camera_image() - tiny.camera_image()) < 1e-6).mean() > 0.85
    assert agree / total >= 0.9
    seen = set(_classes(ray)) | set(_classes(tiny))
    assert seen <= set(range(len(OBJECT_CLASSES))) | {NO_CLASS}
    ray.close()
    tiny.close()


def test_the_time_limit_is_in_the_spec_and_agrees_with_the_envs_own_truncation():
    import gymnasium as gym
    import numpy as np

    from gim.config import SimConfig
    from gim.envs.ids import EPISODE_STEPS

    assert EPISODE_STEPS == SimConfig().episode_steps
    env = gym.make("gim/TreasureSearch-v0", layout_seed=0)
    assert env.spec.max_episode_steps == 150
    env.reset(seed=0)
    stop = np.array([-1.0, -1.0, 1.0, 1.0], dtype=np.float32)  # zero force: the robot waits out the episode
    steps, term, trunc = 0, False, False
    while not (term or trunc) and steps < 200:
        _, _, term, trunc, _ = env.step(stop)
        steps += 1
    assert (steps, term, trunc) == (150, False, True) and env.unwrapped.t == 150
    env.close()
