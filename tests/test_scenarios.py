"""The scenarios' reward rules with real simulation (scripted drives)."""

import math

import numpy as np
import pytest

from gim.envs.nonstationary import n_moved
from gim.envs.scenarios.resource_gathering import HOME_POSE

from conftest import FORWARD, ResourceGatheringEnv, SearchRescueEnv, TreasureSearchEnv, clear_objects, drive

STOP = [-1.0, -1.0, 1.0, 1.0]


def test_driving_onto_a_victim_gives_three_once(make):
    env = make(SearchRescueEnv, layout_seed=0, death_probability=0.0)
    v = next(i for i, o in enumerate(env.objects) if o.kind == "victim")
    clear_objects(env, keep=(v,))
    env.objects[v].xy = np.array([0.0, -2.2])
    env.reset(seed=0, options={"pose": (-1.5, -2.2, 0.0)})
    rewards = np.array([r for _, r, *_ in drive(env, FORWARD, 25)])  # drives over and past it
    assert env.pose[0] > 0.5
    assert rewards.dtype == np.float32 and rewards.shape == (25, 2)
    hits = np.flatnonzero(rewards[:, 0])
    assert len(hits) == 1
    np.testing.assert_array_equal(rewards[hits[0]], [3.0, 0.0])
    np.testing.assert_array_equal(rewards.sum(axis=0), [3.0, 0.0])
    # back over the same victim: never again in this episode
    back = np.array([r for _, r, *_ in drive(env, [1, 1, -1, -1], 25)])
    assert env.pose[0] < -0.5 and back.sum() == 0.0


def test_entering_a_fire_zone_gives_minus_five_per_entry(make):
    env = make(SearchRescueEnv, layout_seed=0, death_probability=0.0)
    f = next(i for i, o in enumerate(env.objects) if o.kind == "fire")
    clear_objects(env, keep=(f,))
    env.objects[f].xy = np.array([0.0, -2.2])
    env.reset(seed=0, options={"pose": (-1.5, -2.2, 0.0)})
    rewards = np.array([r for _, r, *_ in drive(env, FORWARD, 25)])
    entry = np.flatnonzero(rewards[:, 1])
    assert len(entry) == 1  # staying inside the zone is one exposure
    np.testing.assert_array_equal(rewards[entry[0]], [0.0, -5.0])
    back = np.array([r for _, r, *_ in drive(env, [1, 1, -1, -1], 25)])
    np.testing.assert_array_equal(back.sum(axis=0), [0.0, -5.0])  # a second entry


def test_victims_die_with_probability_xi(make):
    env = make(SearchRescueEnv, layout_seed=0, death_probability=1.0)
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.array(STOP, dtype=np.float32))
    assert info["victims_alive"] == 0 and r[0] == 0.0
    assert all(not o.present for o in env.objects if o.kind == "victim")
    env.reset(seed=0)  # a new episode brings them back
    assert all(o.present for o in env.objects)


def test_reaching_a_treasure_ends_the_episode_with_its_value(make):
    env = make(TreasureSearchEnv, layout_seed=1)
    values = sorted(o.value for o in env.objects)
    assert values == [0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7]
    t = max(range(len(env.objects)), key=lambda i: env.objects[i].value)
    clear_objects(env, keep=(t,))
    env.objects[t].xy = np.array([0.0, -2.2])
    env.reset(seed=0, options={"pose": (-1.5, -2.2, 0.0)})
    steps = drive(env, FORWARD, 30)
    ends = [k for k, s in enumerate(steps) if s[2]]
    k = ends[0]
    np.testing.assert_array_equal(steps[k][1], np.float32([-1.0, 23.7]))
    assert not steps[k][3]
    assert all(np.array_equal(s[1], [-1.0, 0.0]) for s in steps[:k])


def test_richer_treasures_lie_farther_from_the_start(make):
    env = make(TreasureSearchEnv, layout_seed=5)
    start = np.array([-2.3, -2.3])
    by_value = sorted(env.objects, key=lambda o: o.value)
    d = [np.hypot(*(o.xy - start)) for o in by_value]
    assert d == sorted(d)


def test_forced_attack_drops_the_resources_and_sends_the_robot_home(make):
    env = make(ResourceGatheringEnv, layout_seed=0, attack_probability=1.0)
    g = next(i for i, o in enumerate(env.objects) if o.kind == "gold")
    e = next(i for i, o in enumerate(env.objects) if o.kind == "enemy")
    home = next(i for i, o in enumerate(env.objects) if o.kind == "home")
    clear_objects(env, keep=(g, e, home))
    env.objects[g].xy = np.array([-0.8, -2.2])
    env.objects[e].xy = np.array([0.6, -2.2])
    env.reset(seed=0, options={"pose": (-1.5, -2.2, 0.0)})
    steps = drive(env, FORWARD, 20)
    carried = [s[4]["carried"] for s in steps]
    attack = next(k for k, s in enumerate(steps) if s[4]["attacked"])
    assert max(carried[:attack]) == 1  # the gold was picked up before the enemy's area
    np.testing.assert_array_equal(steps[attack][1], [0.0, -1.0])
    assert steps[attack][4]["carried"] == 0
    assert env.objects[g].present  # back at its place
    x, y, _ = steps[attack][4]["pose"]
    assert np.hypot(x - HOME_POSE[0], y - HOME_POSE[1]) < 0.05


def test_resources_brought_home_count_one_each(make):
    env = make(ResourceGatheringEnv, layout_seed=0, attack_probability=0.0)
    res = [i for i, o in enumerate(env.objects) if o.kind in ("gold", "gem")][:2]
    home = next(i for i, o in enumerate(env.objects) if o.kind == "home")
    clear_objects(env, keep=(*res, home))
    env.objects[res[0]].xy = np.array([-1.2, -2.2])
    env.objects[res[1]].xy = np.array([-0.4, -2.2])
    env.reset(seed=0, options={"pose": (-1.9, -2.2, 0.0)})
    out = drive(env, FORWARD, 14)
    assert out[-1][4]["carried"] == 2
    back = drive(env, [1, 1, -1, -1], 30)  # reverse home along the same line
    total = np.array([r for _, r, *_ in out + back]).sum(axis=0)
    np.testing.assert_array_equal(total, [2.0, 0.0])
    assert all(env.objects[i].present for i in res)


@pytest.mark.parametrize("cls", [SearchRescueEnv, TreasureSearchEnv, ResourceGatheringEnv])
def test_non_stationary_moves_a_quarter_of_the_objects_every_100_episodes(make, cls):
    env = make(cls, layout_seed=3, non_stationary=True)
    twin = make(cls, layout_seed=3, non_stationary=True)
    movable = [i for i, o in enumerate(env.objects) if o.movable]
    k = math.ceil(0.25 * len(movable))
    assert n_moved(len(movable), 0.25) == k
    before = None
    for ep in range(101):
        env.reset(seed=ep)
        if ep == 99:
            before = env.positions().copy()
        if ep < 100:
            np.testing.assert_array_equal(env.positions(), env.initial_positions)
    moved = np.flatnonzero(np.any(env.positions() != before, axis=1))
    assert len(moved) == k and set(moved) <= set(movable)
    # same seed, same moves; rebuilt directly at episode 100 (resume) too
    twin.reset(seed=0, options={"episode": 100})
    np.testing.assert_array_equal(twin.positions(), env.positions())
    other = make(cls, layout_seed=4, non_stationary=True)
    other.reset(seed=0, options={"episode": 100})
    assert not np.array_equal(other.positions(), env.positions())


def test_stationary_mode_never_moves(make):
    env = make(SearchRescueEnv, layout_seed=3)
    env.reset(seed=0, options={"episode": 500})
    np.testing.assert_array_equal(env.positions(), env.initial_positions)


def test_layout_seed_decides_the_layout(make):
    a = make(SearchRescueEnv, layout_seed=1)
    b = make(SearchRescueEnv, layout_seed=1)
    c = make(SearchRescueEnv, layout_seed=2)
    np.testing.assert_array_equal(a.positions(), b.positions())
    assert not np.array_equal(a.positions(), c.positions())
