"""The env's and the scenarios' config schema (dataclasses): what ``gim.envs`` needs without the rest of the
config (:mod:`gim.config` composes these into the whole schema)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from omegaconf import MISSING


class CameraBackend(str, Enum):
    raycast = "raycast"
    tiny = "tiny"


class ObsFormat(str, Enum):
    compact = "compact"
    image = "image"


@dataclass
class SimConfig:
    control_period: float = 0.1  # s of simulated time per env step (paper-consistent)
    substeps: int = 4  # physics steps per control period (1/40 s each)
    episode_steps: int = 150  # the paper's time-bounded episode


@dataclass
class RobotConfig:
    f_max: float = 10.0  # motor force limit of each wheel (N m)
    wheel_speed_max: float = 10.0  # rad/s at full force (about 0.98 m/s)


@dataclass
class SensorConfig:
    range: float = 1.0  # m
    height: float = 0.15  # m above the floor


@dataclass
class CameraConfig:
    backend: CameraBackend = CameraBackend.raycast
    format: ObsFormat = ObsFormat.compact
    size: int = 64
    fov_deg: float = 60.0
    height: float = 0.3  # m above the floor
    max_depth: float = 8.5  # m, the arena's diagonal


@dataclass
class ArenaConfig:
    size: float = 6.0  # m, walled square
    object_height: float = 0.5  # every wall, obstacle and scenario object
    object_half_size: float = 0.15  # scenario objects are 0.3 m pillars


@dataclass
class NonStationaryConfig:
    every_episodes: int = 100
    fraction: float = 0.25


@dataclass
class ScenarioConfig:
    """Base of every scenario's parameters; ``name`` is the group option."""

    name: str = MISSING
    target: str = ""  # the Scenario subclass, "module:Class" (the registry: conf/scenario/*.yaml)
    tlo_objective: int = 0  # TLO: index of the thresholded (primary) objective
    tlo_thresholds: list[float] = field(default_factory=list)  # TLO: the threshold grid (episode return)
    hv_reference: list[float] = field(default_factory=list)  # hypervolume reference point (per objective)


@dataclass
class EnvConfig:
    """Everything an env needs besides the scenario; ``gim.envs`` uses it standalone."""

    sim: SimConfig = field(default_factory=SimConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    arena: ArenaConfig = field(default_factory=ArenaConfig)
    nonstationary: NonStationaryConfig = field(default_factory=NonStationaryConfig)
