"""Treasure search (TS): the continuous deep-sea-treasure."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from gim.envs.scenarios.base import CORNER_START, Scenario, SceneObject, distance
from gim.schema import ScenarioConfig

if TYPE_CHECKING:
    from gim.envs.robot_env import RobotEnv


@dataclass
class TreasureSearchConfig(ScenarioConfig):
    name: str = "ts"
    target: str = "gim.envs.scenarios.treasure_search:TreasureSearch"
    treasure_values: list[float] = field(
        default_factory=lambda: [0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7]
    )
    time_penalty: float = -1.0
    reach_radius: float = 0.4


class TreasureSearch(Scenario):
    """-1 every step; reaching a treasure gives its value and ends the episode.

    ## Description
    A continuous deep-sea-treasure in the walled 6 x 6 m arena: ten treasure
    pillars whose values follow the deep-sea-treasure convex front (0.7, 8.2,
    11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7), the richer ones farther
    from the start.

    ## Observation Space
    ``Box(0, 1, (16 + camera_dim,))``, as every gim env.

    ## Action Space
    ``Box(-1, 1, (4,))``: ``[F_left, F_right, D_left, D_right]``.

    ## Reward Space
    ``[r_time, r_treasure]``: -1 on every step; the treasure's value on the
    step the robot's centre comes within ``reach_radius`` = 0.4 m of it.

    ## Starting State
    The lower-left corner (-2.3, -2.3) facing the arena's centre, heading
    jittered by up to 0.2 rad.  Layout drawn from ``layout_seed``.

    ## Episode End
    Terminated when a treasure is reached; truncated after 150 steps.
    """

    name = "ts"
    env_id = "gim/TreasureSearch-v0"
    label = "TS"
    order = 1
    config_cls = TreasureSearchConfig

    objectives = ("time", "treasure")

    def __init__(self, cfg: TreasureSearchConfig) -> None:
        super().__init__(cfg)
        self.reward_low = (cfg.time_penalty, 0.0)
        self.reward_high = (0.0, max(cfg.treasure_values))

    def layout(self, rng, place) -> list[SceneObject]:
        """Treasures at free positions; richer ones farther from the start."""
        values = sorted(self.cfg.treasure_values)
        pts = place(rng, len(values), [])
        start = np.array(CORNER_START[:2])
        pts = sorted(pts, key=lambda p: distance(p, start))
        return [SceneObject("treasure", p, value=float(v)) for p, v in zip(pts, values, strict=True)]

    def step(self, env: RobotEnv, rng: np.random.Generator):
        xy = np.array(env.pose[:2])
        reached = [o for o in env.objects if o.present and distance(xy, o.xy) <= self.cfg.reach_radius]
        treasure = 0.0
        if reached:
            treasure = min(reached, key=lambda o: distance(xy, o.xy)).value
        reward = np.array([self.cfg.time_penalty, treasure], dtype=np.float32)
        return reward, bool(reached), {"treasure": treasure}
