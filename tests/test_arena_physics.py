"""The robot, its wheels and sensors in the real PyBullet arena."""

import numpy as np

from gim.envs.robot import decode_action, wheel_target_velocities
from gim.envs.sensors import SENSOR_ANGLES_DEG, sensor_layout

from conftest import FORWARD, ArenaEnv, TreasureSearchEnv, drive


def test_decode_action_follows_the_four_controls():
    c = decode_action(np.array([1.0, -1.0, 0.0, -0.5]))
    assert (c.force_left, c.force_right, c.dir_left, c.dir_right) == (1.0, 0.0, 1, -1)
    c = decode_action(np.array([0.0, 0.5, -0.01, 0.3]))
    assert c.force_left == 0.5 and c.force_right == 0.75
    assert wheel_target_velocities(c, 10.0) == (-5.0, 7.5)


def test_sensor_layout_is_the_pioneer_rings():
    origins, dirs = sensor_layout()
    assert len(SENSOR_ANGLES_DEG) == 16
    angles = np.rad2deg(np.arctan2(dirs[:, 1], dirs[:, 0]))
    np.testing.assert_allclose(angles[:8], [-90, -50, -30, -10, 10, 30, 50, 90], atol=1e-9)
    assert (origins[:8, 0] > 0).all() and (origins[8:, 0] < 0).all()  # front ring ahead, rear behind


def test_driving_into_a_wall_stops_the_robot_and_front_sensors_read_near_zero(make):
    env = make(ArenaEnv)
    env.reset(seed=0, options={"pose": (1.5, 0.3, 0.0)})
    drive(env, FORWARD, 40)
    x_before = env.pose[0]
    results = drive(env, FORWARD, 10)
    x, y, yaw = env.pose
    assert abs(x - x_before) < 0.01  # it has stopped
    assert 2.70 < x < 2.80  # front face (0.2275 m ahead) against the wall at x = 3
    obs = results[-1][0]
    front = obs[[3, 4]]  # the -10 and +10 degree sensors
    assert (front < 0.05).all()
    assert obs[0] == 1.0 and obs[7] > 0.9  # sideways sensors see nothing within 1 m at y=0.3


def test_forward_drive_moves_straight_and_reports_rpm(make):
    env = make(ArenaEnv)
    env.reset(seed=0, options={"pose": (-2.0, -2.4, 0.0)})
    obs, r, term, trunc, info = drive(env, FORWARD, 10)[-1]
    x, y, yaw = env.pose
    assert 0.8 < x + 2.0 < 1.2  # about 1 m/s for 1 s
    assert abs(y + 2.4) < 0.05 and abs(yaw) < 0.05
    assert info["rpm"] > 0.95 and info["directions"] == (1, 1)
    assert r.shape == (0,) and r.dtype == np.float32


def test_turning_in_place_with_opposite_directions(make):
    env = make(ArenaEnv)
    env.reset(seed=0, options={"pose": (-2.0, -2.0, 0.0)})
    drive(env, [1.0, 1.0, -1.0, 1.0], 5)  # left wheel backward, right forward: turn left
    x, y, yaw = env.pose
    assert yaw > 0.5 and np.hypot(x + 2.0, y + 2.0) < 0.1


def test_episodes_are_truncated_after_150_steps(make):
    env = make(ArenaEnv)
    env.reset(seed=1)
    flags = [(te, tr) for _, _, te, tr, _ in drive(env, [-1, -1, 1, 1], 150)]
    assert flags[-1] == (False, True) and not any(tr for _, tr in flags[:-1])


def test_two_envs_in_one_process_do_not_interfere(make):
    a = make(ArenaEnv)
    b = make(TreasureSearchEnv, layout_seed=2)
    a.reset(seed=0, options={"pose": (-2.0, -2.4, 0.0)})
    b.reset(seed=0)
    pose_b = b.pose
    drive(a, FORWARD, 10)
    assert b.robot.pose() == pose_b
    assert a.sim.client._client != b.sim.client._client


def test_same_seed_gives_the_same_trajectory(make):
    runs = []
    for _ in range(2):
        env = make(TreasureSearchEnv, layout_seed=4)
        obs, _ = env.reset(seed=7)
        acts = np.random.default_rng(0).uniform(-1, 1, (30, 4))
        traj = [obs] + [env.step(a)[0] for a in acts]
        runs.append(np.array(traj))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_the_ray_batch_gives_what_pybullets_client_and_the_class_table_give(make):
    """``Simulation.cast_rays`` (pybullet called directly, one shifted class table) against BulletClient's own
    ``rayTestBatch`` and ``classes_of``, for the camera's rays (zones included) and the sonar's, at 20 poses of
    a TS layout: the same fractions, classes and body ids, bit for bit."""
    from gim.envs.camera import SOLID, ZONE

    env = make(TreasureSearchEnv)
    env.reset(seed=0)
    u = env.unwrapped
    sim, rng = u.sim, np.random.default_rng(0)
    hit_classes = set()
    for _ in range(20):
        pose = (*rng.uniform(-1.2, 1.2, 2), rng.uniform(-np.pi, np.pi))
        for start, end, mask in (
            (*u.sensors.rays(pose), SOLID),
            (
                np.tile([*pose[:2], 0.1], (64, 1)),
                np.column_stack([rng.uniform(-3, 3, (64, 2)), np.full(64, 0.1)]),
                SOLID | ZONE,
            ),
        ):
            frac, cls, uid = sim.cast_rays(start, end, mask)
            hits = sim.client.rayTestBatch(start.tolist(), end.tolist(), collisionFilterMask=mask)
            want_uid = np.array([h[0] for h in hits], dtype=np.int64)
            np.testing.assert_array_equal(uid, want_uid)
            np.testing.assert_array_equal(frac, np.where(want_uid >= 0, [h[2] for h in hits], 1.0))
            np.testing.assert_array_equal(cls, sim.classes_of(want_uid))
            hit_classes.update(cls.tolist())
    assert len(hit_classes) >= 3  # walls, treasures or zones, and nothing: the table was exercised
