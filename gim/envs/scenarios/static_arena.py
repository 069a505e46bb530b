"""The static arena: the skill-learning world, with no objectives of its own."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gim.envs.scenarios.base import Scenario, SceneObject
from gim.schema import ScenarioConfig

if TYPE_CHECKING:
    from gim.envs.robot_env import RobotEnv


@dataclass
class ArenaScenarioConfig(ScenarioConfig):
    name: str = "arena"
    target: str = "gim.envs.scenarios.static_arena:StaticArena"


class StaticArena(Scenario):
    """No objects and an empty reward vector; skills add their own reward.

    ## Description
    The static setup shared by every scenario: a walled 6 x 6 m square with
    four fixed obstacles.  The generic skills are learned here.

    ## Observation Space
    ``Box(0, 1, (16 + camera_dim,))``, as every gim env.

    ## Action Space
    ``Box(-1, 1, (4,))``: ``[F_left, F_right, D_left, D_right]``.

    ## Reward Space
    Empty (shape ``(0,)``): the arena has no objectives; a skill's reward
    wraps it.

    ## Starting State
    A uniformly random free pose (position at least 0.45 m from every wall
    and obstacle, any heading), or ``options={"pose": (x, y, yaw)}``.

    ## Episode End
    Truncated after 150 steps.
    """

    name = "arena"
    env_id = "gim-skills/Arena-v0"  # its own namespace: every gim/* id is multi-objective (reward_dim >= 1)
    label = "arena"
    compared = False
    order = -1
    config_cls = ArenaScenarioConfig

    objectives = ()
    reward_low = ()
    reward_high = ()

    def layout(self, rng, place) -> list[SceneObject]:
        return []

    def keep_clear(self) -> list[np.ndarray]:
        return []

    def start_pose(self, rng, env):
        """A uniformly random free pose."""
        from gim.envs.arena import clearance
        from gim.envs.robot_env import PLACE_MARGIN

        h = env.cfg.arena.size / 2.0 - PLACE_MARGIN
        while True:
            p = rng.uniform(-h, h, size=2)
            if clearance(p, env.boxes) >= PLACE_MARGIN:
                return float(p[0]), float(p[1]), float(rng.uniform(-np.pi, np.pi))

    def step(self, env: RobotEnv, rng):
        return np.zeros(0, dtype=np.float32), False, {}
