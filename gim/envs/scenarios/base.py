"""What every scenario provides to the robot env: objects, start pose, reward rules, and its registry entry.

A scenario is a *task* in panda-gym's sense: it knows its objects and its
vector reward; the one env class (``gim.envs.robot_env.RobotEnv(scenario=...)``)
composes it with the arena, the robot and its sensors.  Its class attributes
are its registry entry (``gim.envs.scenarios.registry``): name, Gymnasium id,
objectives, report label, config schema and how its zones are drawn.  A new
scenario is one module with a subclass plus one file in ``conf/scenario/``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gim.schema import ScenarioConfig

if TYPE_CHECKING:
    from gim.envs.robot_env import RobotEnv

#: Start pose of the scenarios that do not draw one (x, y, yaw): the lower-left corner.
CORNER_START = (-2.3, -2.3, np.pi / 4)


@dataclass(frozen=True)
class Zone:
    """An area drawn around an object in the top-down pictures (a fire zone, an enemy's reach)."""

    shape: str  # "circle" (size: radius) or "square" (size: half side)
    size: float
    rgba: tuple[float, float, float, float]


@dataclass
class SceneObject:
    """One scenario object: its class, current position and whether it is present."""

    kind: str  # one of gim.envs.sim.OBJECT_CLASSES
    xy: np.ndarray
    movable: bool = True
    present: bool = True
    body: int = -1
    value: float = 0.0  # e.g. a treasure's value


class Scenario(ABC):
    """Objects, start pose and vector reward of one multi-objective task.

    The class docstring is the env's documentation (MO-Gymnasium's template:
    Description, Observation Space, Action Space, Reward Space, Starting
    State, Episode End); ``RobotEnv`` shows it as its own.
    """

    #: the ``scenario=`` option; must match conf/scenario/<name>.yaml
    name: str = ""
    #: the Gymnasium id (``gim/<Name>-v0``)
    env_id: str = ""
    #: the short name in reports and figures
    label: str = ""
    #: whether phase 2 compares methods here (``gim reproduce``, ``gim report``); the skill arena: False
    compared: bool = True
    #: the report's order (the paper's scenarios 0-2; others after them)
    order: int = 9
    #: the schema of its ``scenario.*`` config node (a dataclass extending ScenarioConfig)
    config_cls: type[ScenarioConfig] = ScenarioConfig
    #: objective names in the order of the reward vector (part of the API)
    objectives: tuple[str, ...] = ()
    #: per-objective bounds of one step's reward
    reward_low: tuple[float, ...] = ()
    reward_high: tuple[float, ...] = ()

    def __init__(self, cfg: ScenarioConfig) -> None:
        self.cfg = cfg

    @property
    def n_objectives(self) -> int:
        return len(self.objectives)

    @abstractmethod
    def layout(self, rng: np.random.Generator, place: Any) -> list[SceneObject]:
        """The initial objects; ``place(rng, n, taken)`` draws ``n`` free positions."""

    def start_pose(self, rng: np.random.Generator, env: RobotEnv) -> tuple[float, float, float]:
        """The robot's pose at the start of an episode."""
        x, y, yaw = CORNER_START
        return x, y, yaw + float(rng.uniform(-0.2, 0.2))

    def keep_clear(self) -> list[np.ndarray]:
        """Points no object may be placed near (the start)."""
        return [np.array(CORNER_START[:2])]

    def reset(self, env: RobotEnv, rng: np.random.Generator) -> None:
        """Per-episode state (called after the robot is placed)."""

    def zones(self, obj: SceneObject) -> list[Zone]:
        """The areas drawn around ``obj`` in the top-down pictures (none by default)."""
        return []

    @abstractmethod
    def step(self, env: RobotEnv, rng: np.random.Generator) -> tuple[np.ndarray, bool, dict]:
        """One control step's reward vector, whether the episode ended, and info."""


def distance(a: np.ndarray, b: np.ndarray) -> float:
    """Euclidean distance of two 2-D points."""
    return float(np.hypot(a[0] - b[0], a[1] - b[1]))


def inside_square(p: np.ndarray, center: np.ndarray, half: float) -> bool:
    """Whether p lies in the axis-aligned square of half side ``half`` around ``center``."""
    return bool(abs(p[0] - center[0]) <= half and abs(p[1] - center[1]) <= half)
