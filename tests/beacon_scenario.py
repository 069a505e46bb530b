"""A scenario of one's own, as ``docs/extending.md`` shows it: one class in any importable module (the env ids
are registered when ``gim.envs`` is first imported, which imports every registered scenario's module)."""

from dataclasses import dataclass

import numpy as np

from gim.envs.scenarios.base import Scenario, SceneObject, Zone, distance
from gim.schema import ScenarioConfig


class Beacon(Scenario):
    """Stay near the beacon, quickly.

    ## Description
    One gold pillar, the beacon, somewhere in the arena.

    ## Reward Space
    ``[r_beacon, r_time]``: ``+bonus`` on every step the robot's centre is within ``radius`` of the beacon,
    -1 on every step.

    ## Episode End
    Truncated after 150 steps.
    """

    name = "beacon"
    env_id = "gim/Beacon-v0"
    label = "BEACON"
    objectives = ("beacon", "time")

    @dataclass
    class Config(ScenarioConfig):
        name: str = "beacon"
        bonus: float = 2.0
        radius: float = 0.6

    config_cls = Config

    def __init__(self, cfg) -> None:
        super().__init__(cfg)
        self.reward_low, self.reward_high = (0.0, -1.0), (cfg.bonus, 0.0)

    def layout(self, rng, place):
        return [SceneObject("gold", place(rng, 1, [])[0])]

    def zones(self, obj):
        return [Zone("circle", self.cfg.radius, (0.9, 0.8, 0.1, 0.15))]

    def step(self, env, rng):
        near = distance(np.array(env.pose[:2]), env.objects[0].xy) <= self.cfg.radius
        return np.array([self.cfg.bonus * near, -1.0], dtype=np.float32), False, {"near": bool(near)}
