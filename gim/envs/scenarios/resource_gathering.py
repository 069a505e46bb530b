"""Resource gathering (RG): collect gold and gems, bring them home, avoid enemies."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gim.envs.scenarios.base import Scenario, SceneObject, Zone, distance
from gim.schema import ScenarioConfig

if TYPE_CHECKING:
    from gim.envs.robot_env import RobotEnv

HOME_XY = np.array([-2.55, -2.55])  # the home marker, in the lower-left corner
HOME_POSE = (-2.2, -2.2, np.pi / 4)  # where the robot starts and is sent after an attack


@dataclass
class ResourceGatheringConfig(ScenarioConfig):
    name: str = "rg"
    target: str = "gim.envs.scenarios.resource_gathering:ResourceGathering"
    gold: int = 2
    gems: int = 2
    enemies: int = 2
    attack_probability: float = 0.1
    enemy_radius: float = 0.8  # the enemy's area
    pickup_radius: float = 0.35
    home_radius: float = 0.5


class ResourceGathering(Scenario):
    """+1 per resource brought home; an attack in an enemy's area gives -1.

    ## Description
    Resource gathering in the walled 6 x 6 m arena: gold (yellow) and gem
    (blue) pillars to collect and bring home (the green pillar in the
    lower-left corner), enemies (purple pillars) whose area (radius
    ``enemy_radius`` = 0.8 m) to avoid.  A resource is picked up when the
    robot's centre comes within ``pickup_radius`` = 0.35 m; brought home it is
    counted and reappears at its place, so it can be gathered again.  Home is
    fixed; only resources and enemies move in non-stationary mode.

    ## Observation Space
    ``Box(0, 1, (16 + camera_dim,))``, as every gim env.

    ## Action Space
    ``Box(-1, 1, (4,))``: ``[F_left, F_right, D_left, D_right]``.

    ## Reward Space
    ``[r_resources, r_enemy]``: +1 for each carried resource on the step the
    robot comes within ``home_radius`` = 0.5 m of home; within an enemy's area
    an attack happens with probability 0.1 per step: -1, the carried resources
    are lost (they reappear at their places) and the robot is sent home.

    ## Starting State
    At home, (-2.2, -2.2), facing the centre, heading jittered by up to 0.2 rad.

    ## Episode End
    Truncated after 150 steps; the scenario never terminates an episode.
    """

    name = "rg"
    env_id = "gim/ResourceGathering-v0"
    label = "RG"
    order = 2
    config_cls = ResourceGatheringConfig

    objectives = ("resources", "enemy")

    def __init__(self, cfg: ResourceGatheringConfig) -> None:
        super().__init__(cfg)
        self.reward_low = (0.0, -1.0)
        self.reward_high = (float(cfg.gold + cfg.gems), 0.0)
        self.carried: list[SceneObject] = []

    def keep_clear(self) -> list[np.ndarray]:
        return [np.array(HOME_POSE[:2]), HOME_XY]

    def layout(self, rng, place) -> list[SceneObject]:
        c = self.cfg
        pts = place(rng, c.gold + c.gems + c.enemies, [])
        kinds = ["gold"] * c.gold + ["gem"] * c.gems + ["enemy"] * c.enemies
        objs = [SceneObject(k, p) for k, p in zip(kinds, pts, strict=True)]
        return objs + [SceneObject("home", HOME_XY.copy(), movable=False)]

    def zones(self, obj: SceneObject) -> list[Zone]:
        """An enemy's area (where attacks happen) and home's (where resources count)."""
        if obj.kind == "enemy":
            return [Zone("circle", self.cfg.enemy_radius, (0.5, 0.0, 0.5, 0.12))]
        if obj.kind == "home":
            return [Zone("circle", self.cfg.home_radius, (0.0, 0.5, 0.0, 0.15))]
        return []

    def start_pose(self, rng, env):
        x, y, yaw = HOME_POSE
        return x, y, yaw + float(rng.uniform(-0.2, 0.2))

    def reset(self, env: RobotEnv, rng: np.random.Generator) -> None:
        self.carried = []

    def step(self, env: RobotEnv, rng: np.random.Generator):
        c = self.cfg
        xy = np.array(env.pose[:2])
        for o in env.objects:
            if o.kind in ("gold", "gem") and o.present and distance(xy, o.xy) <= c.pickup_radius:
                self.carried.append(o)
                env.set_present(o, False)
        r_enemy = 0.0
        attacked = False
        in_area = any(o.kind == "enemy" and distance(xy, o.xy) <= c.enemy_radius for o in env.objects)
        if in_area and rng.random() < c.attack_probability:
            attacked = True
            r_enemy = -1.0
            self._drop_carried(env)
            env.teleport_robot(self.start_pose(rng, env))
            xy = np.array(env.pose[:2])
        r_resources = 0.0
        home = next(o for o in env.objects if o.kind == "home")
        if self.carried and distance(xy, home.xy) <= c.home_radius:
            r_resources = float(len(self.carried))
            self._drop_carried(env)  # delivered: each reappears at its place
        info = {"carried": len(self.carried), "attacked": attacked}
        return np.array([r_resources, r_enemy], dtype=np.float32), False, info

    def _drop_carried(self, env: RobotEnv) -> None:
        for o in self.carried:
            env.set_present(o, True)
        self.carried = []
