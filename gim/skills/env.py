"""The skill-training env: the static arena (``gim-skills/Arena-v0``) rewarded by one skill.

Skills are trained only on their own reward in the static arena, never on a
scenario's.  Bounce back and turn around episodes start facing an obstacle
closer than ``tau``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from gim.envs.robot import BODY_LENGTH
from gim.envs.robot_env import RobotEnv
from gim.schema import EnvConfig
from gim.skills.rewards import TAU, Skill, SkillInput, skill_by_name

ROBOT_RADIUS = 0.3  # m, the body's half diagonal


def view_side(columns: np.ndarray, size: int) -> int:
    """-1 if every given column is in the view's left half, +1 if all in the right, else 0."""
    if columns.size == 0:
        return 0
    if (columns < size / 2).all():
        return -1
    if (columns >= size / 2).all():
        return +1
    return 0


def facing_obstacle_pose(rng: np.random.Generator, env: RobotEnv, tau: float) -> tuple[float, float, float]:
    """A pose whose front is within ``tau`` of a wall or obstacle, facing it."""
    from gim.envs.arena import clearance

    boxes = env.boxes
    for _ in range(10_000):
        b = boxes[int(rng.integers(len(boxes)))]
        axis = int(rng.integers(2))
        sign = 1 if rng.random() < 0.5 else -1
        (cx, cy), (hx, hy) = b.center, b.half_extents
        gap = rng.uniform(0.05, tau - 0.05)  # front face to the obstacle
        off = BODY_LENGTH / 2 + gap
        if axis == 0:
            x = cx + sign * (hx + off)
            y = cy + rng.uniform(-hy, hy)
            yaw = np.pi if sign > 0 else 0.0
        else:
            x = cx + rng.uniform(-hx, hx)
            y = cy + sign * (hy + off)
            yaw = -np.pi / 2 if sign > 0 else np.pi / 2
        p = np.array([x, y])
        h = env.cfg.arena.size / 2
        if abs(x) > h - ROBOT_RADIUS or abs(y) > h - ROBOT_RADIUS:
            continue
        others = [o for o in boxes if o is not b]
        if clearance(p, others) < ROBOT_RADIUS + 0.05:
            continue
        return float(x), float(y), float(yaw + rng.uniform(-0.3, 0.3))
    raise RuntimeError("no pose facing an obstacle found")


def wrap_angle(a: float) -> float:
    """An angle in [-pi, pi)."""
    return float((a + np.pi) % (2 * np.pi) - np.pi)


def step_motion(before: tuple[float, float, float], after: tuple[float, float, float]) -> tuple[float, float]:
    """(forward displacement along the starting heading in m, yaw change in rad) from one pose to the next."""
    x0, y0, yaw0 = before
    x1, y1, yaw1 = after
    return float((x1 - x0) * np.cos(yaw0) + (y1 - y0) * np.sin(yaw0)), wrap_angle(yaw1 - yaw0)


class SkillEnv(gym.Env):
    """``gim-skills/Arena-v0`` whose scalar reward is one skill's."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        skill: str | Skill,
        env_config: EnvConfig | dict | None = None,
        tau: float = TAU,
        world: RobotEnv | None = None,
    ):
        self.skill = skill_by_name(skill) if isinstance(skill, str) else skill
        #: the robot's world: the static arena, or one given (``gim lifelong``: a scenario whose objects appear)
        self.arena = world if world is not None else RobotEnv("arena", env_config=env_config)
        self.tau = float(tau)
        self.observation_space = self.arena.observation_space
        self.action_space = self.arena.action_space
        self._start_body = -1
        self._start_side = 0
        self._start_yaw = 0.0
        self._start_nearest = 0.0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        opts = dict(options or {})
        if self.skill.starts_facing_obstacle and "pose" not in opts:
            opts["pose"] = facing_obstacle_pose(self.np_random, self.arena, self.tau)
        obs, info = self.arena.reset(seed=int(self.np_random.integers(2**31)), options=opts)
        frame = self.arena.last_frame
        size = self.arena.camera.size
        seen = frame.body[frame.body >= 0]
        self._start_body, self._start_side = -1, 0
        if seen.size:
            near = frame.body[int(np.argmin(np.where(frame.body >= 0, frame.depth, np.inf)))]
            self._start_body = int(near)
            cols = np.flatnonzero(frame.body == near)
            self._start_side = -1 if cols.mean() < size / 2 else +1
        self._start_yaw = self.arena.pose[2]
        self._start_nearest = float(self.arena.last_sensors.min() * self.arena.sensors.range)
        return obs, info

    def skill_input(self, info: dict, before: tuple[float, float, float] | None = None) -> SkillInput:
        """The reward's view of the step just taken (``before``: the pose the step started from)."""
        frame = self.arena.last_frame
        cols = np.flatnonzero(frame.body == self._start_body) if self._start_body >= 0 else np.array([])
        turned = abs(wrap_angle(self.arena.pose[2] - self._start_yaw))
        forward, yaw_rate = step_motion(before if before is not None else self.arena.pose, self.arena.pose)
        return SkillInput(
            force_left=info["forces"][0],
            force_right=info["forces"][1],
            dir_left=info["directions"][0],
            dir_right=info["directions"][1],
            rpm=info["rpm"],
            distances=self.arena.last_sensors * self.arena.sensors.range,
            start_side=self._start_side,
            obstacle_side=view_side(cols, self.arena.camera.size),
            heading_change_deg=float(np.rad2deg(turned)),
            forward=forward,
            yaw_rate=yaw_rate,
            start_nearest=self._start_nearest,
        )

    def step(self, action):
        before = self.arena.pose
        obs, _, terminated, truncated, info = self.arena.step(action)
        reward = float(self.skill.reward(self.skill_input(info, before)))
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self.arena.close()


__all__ = ["SkillEnv", "facing_obstacle_pose", "step_motion", "view_side", "wrap_angle"]
