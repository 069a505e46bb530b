"""Search and rescue (SAR): find victims, avoid fire."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gim.envs.scenarios.base import Scenario, SceneObject, Zone, distance, inside_square
from gim.schema import ScenarioConfig

if TYPE_CHECKING:
    from gim.envs.robot_env import RobotEnv


@dataclass
class SearchRescueConfig(ScenarioConfig):
    name: str = "sar"
    target: str = "gim.envs.scenarios.search_rescue:SearchRescue"
    victims: int = 4
    fires: int = 4
    victim_reward: float = 3.0
    fire_penalty: float = -5.0
    death_probability: float = 0.002  # xi, per victim per step
    detect_radius: float = 0.5  # a victim is detected when the robot is this close
    fire_half_size: float = 0.3  # a fire zone is a square of this half side


class SearchRescue(Scenario):
    """Victims give +3 once each when detected; each entry into a fire zone gives -5.

    ## Description
    Search and rescue in the walled 6 x 6 m arena: victims (human pillars) to
    find and fire zones (red pillars) to avoid.  Each victim dies (disappears
    and can no longer be detected) with probability ``death_probability``
    (xi, default 0.002) per step until it is detected.

    ## Observation Space
    ``Box(0, 1, (16 + camera_dim,))``: 16 proximity readings (1 = nothing within
    1 m), then the camera (``compact``: 64 depths and 64 class greys; ``image``:
    the 64 x 64 picture flattened).

    ## Action Space
    ``Box(-1, 1, (4,))``: ``[F_left, F_right, D_left, D_right]``.

    ## Reward Space
    ``[r_victim, r_fire]``: +3 for each victim detected (the robot's centre
    within ``detect_radius`` = 0.5 m of it; each victim counts once per
    episode), -5 for each entry into a fire zone (a square of half side 0.3 m
    around a fire).

    ## Starting State
    The lower-left corner (-2.3, -2.3) facing the arena's centre, heading
    jittered by up to 0.2 rad.  Layout drawn from ``layout_seed``.

    ## Episode End
    Truncated after 150 steps; the scenario never terminates an episode.
    """

    name = "sar"
    env_id = "gim/SearchRescue-v0"
    label = "SAR"
    order = 0
    config_cls = SearchRescueConfig

    objectives = ("victim", "fire")

    def __init__(self, cfg: SearchRescueConfig) -> None:
        super().__init__(cfg)
        self.reward_low = (0.0, cfg.fire_penalty * cfg.fires)
        self.reward_high = (cfg.victim_reward * cfg.victims, 0.0)
        self.detected: set[int] = set()
        self.in_fire: set[int] = set()

    def layout(self, rng, place) -> list[SceneObject]:
        c = self.cfg
        pts = place(rng, c.victims + c.fires, [])
        return [SceneObject("victim", p) for p in pts[: c.victims]] + [SceneObject("fire", p) for p in pts[c.victims :]]

    def reset(self, env: RobotEnv, rng: np.random.Generator) -> None:
        self.detected = set()
        xy = np.array(env.pose[:2])
        self.in_fire = self._fires_containing(env, xy)

    def zones(self, obj: SceneObject) -> list[Zone]:
        """A fire's zone: the square whose entry costs ``fire_penalty``."""
        return [Zone("square", self.cfg.fire_half_size, (1.0, 0.0, 0.0, 0.2))] if obj.kind == "fire" else []

    def _fires_containing(self, env: RobotEnv, xy: np.ndarray) -> set[int]:
        half = self.cfg.fire_half_size
        return {i for i, o in enumerate(env.objects) if o.kind == "fire" and inside_square(xy, o.xy, half)}

    def step(self, env: RobotEnv, rng: np.random.Generator):
        c = self.cfg
        xy = np.array(env.pose[:2])
        r_victim = 0.0
        victims = [i for i, o in enumerate(env.objects) if o.kind == "victim"]
        for i in victims:
            o = env.objects[i]
            if o.present and i not in self.detected and distance(xy, o.xy) <= c.detect_radius:
                self.detected.add(i)
                r_victim += c.victim_reward
        deaths = rng.random(len(victims)) < c.death_probability
        for i, dies in zip(victims, deaths, strict=True):
            if dies and i not in self.detected:
                env.set_present(env.objects[i], False)
        inside = self._fires_containing(env, xy)
        entries = inside - self.in_fire
        self.in_fire = inside
        r_fire = c.fire_penalty * len(entries)
        info = {
            "victims_detected": len(self.detected),
            "victims_alive": sum(env.objects[i].present for i in victims),
            "fire_entries": len(entries),
        }
        return np.array([r_victim, r_fire], dtype=np.float32), False, info
