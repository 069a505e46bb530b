"""The paper's generic skill set (Table "Generic skill set and dedicated reward functions").

Each reward is a small pure function of one step's :class:`SkillInput`: the
decoded wheel controls, the normalised rpm, the proximity distances and the
camera's per-column reading.  Precision the table leaves open (DESIGN.md 5):

* ``F_right ~ F_left`` means ``|F_right - F_left| <= 0.1 F_max``;
* ``rpm`` is the mean wheel speed normalised to [0, 1] by the maximum;
* bounce back gives -1 when any proximity sensor reads under ``tau`` (0.3 m);
* turn around gives 1 on a step where the obstacle seen at the episode's start
  lies in the other half of the camera's view, or is out of view behind (the
  heading has turned by at least 150 degrees).

Note: the table defines "turn right" as *more force on the right wheel* (and
"turn left" as more on the left), which on a differential drive turns the
robot the other way.  It is followed here as written.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

FORCE_TOLERANCE = 0.1  # |F_right - F_left| <= 0.1 F_max counts as equal
TAU = 0.3  # m, bounce back's distance
TURN_AROUND_DEG = 150.0


@dataclass(frozen=True)
class SkillInput:
    """What a skill reward may look at in one step."""

    force_left: float  # fraction of F_max, [0, 1]
    force_right: float
    dir_left: int  # +1 forward, -1 backward
    dir_right: int
    rpm: float  # mean wheel speed / maximum, [0, 1]
    distances: np.ndarray  # (16,) proximity distances in metres (range where nothing)
    start_side: int = 0  # turn around: side of the view the obstacle was on at the start (-1 left, +1 right)
    obstacle_side: int = 0  # turn around: side it is on now (0 = not in view)
    heading_change_deg: float = 0.0  # turn around: |heading - heading at the start|


def forces_equal(x: SkillInput, tol: float = FORCE_TOLERANCE) -> bool:
    """The table's ``F_right ~ F_left``."""
    return abs(x.force_right - x.force_left) <= tol + 1e-12


def both(x: SkillInput, direction: int) -> bool:
    """``D_right = D_left = direction``."""
    return x.dir_left == direction and x.dir_right == direction


def move_forward(x: SkillInput) -> float:
    return 1.0 if forces_equal(x) and both(x, +1) else 0.0


def move_backward(x: SkillInput) -> float:
    return 1.0 if forces_equal(x) and both(x, -1) else 0.0


def turn_right(x: SkillInput) -> float:
    return 1.0 if x.force_right > x.force_left and both(x, +1) else 0.0


def turn_left(x: SkillInput) -> float:
    return 1.0 if x.force_right < x.force_left and both(x, +1) else 0.0


def quick_forward(x: SkillInput) -> float:
    return x.rpm if forces_equal(x) and both(x, +1) else 0.0


def quick_backward(x: SkillInput) -> float:
    return x.rpm if forces_equal(x) and both(x, -1) else 0.0


def quick_turn_right(x: SkillInput) -> float:
    return x.rpm if x.force_right > x.force_left and both(x, +1) else 0.0


def quick_turn_left(x: SkillInput) -> float:
    return x.rpm if x.force_right < x.force_left and both(x, +1) else 0.0


def bounce_back(x: SkillInput, tau: float = TAU) -> float:
    return -1.0 if bool(np.any(np.asarray(x.distances) < tau)) else 0.0


def turn_around(x: SkillInput) -> float:
    behind = x.heading_change_deg >= TURN_AROUND_DEG
    other_half = x.start_side != 0 and x.obstacle_side == -x.start_side
    return 1.0 if behind or other_half else 0.0


@dataclass(frozen=True)
class Skill:
    """One generic skill: its name, reward function and success threshold."""

    name: str
    reward: Callable[[SkillInput], float]
    threshold: float  # an evaluation episode succeeds at this mean step reward
    starts_facing_obstacle: bool = False
    success_by_any_step: bool = False  # turn around: one rewarded step is a success


#: The ten skills in the paper's table order (the order is part of the library's API).
SKILLS: tuple[Skill, ...] = (
    Skill("move_forward", move_forward, 0.8),
    Skill("move_backward", move_backward, 0.8),
    Skill("turn_right", turn_right, 0.8),
    Skill("turn_left", turn_left, 0.8),
    Skill("quick_forward", quick_forward, 0.5),
    Skill("quick_backward", quick_backward, 0.5),
    Skill("quick_turn_right", quick_turn_right, 0.5),
    Skill("quick_turn_left", quick_turn_left, 0.5),
    Skill("bounce_back", bounce_back, -0.2, starts_facing_obstacle=True),
    Skill("turn_around", turn_around, 1.0, starts_facing_obstacle=True, success_by_any_step=True),
)
SKILL_NAMES: tuple[str, ...] = tuple(s.name for s in SKILLS)


def skill_by_name(name: str) -> Skill:
    """The skill called ``name``; ValueError naming the valid ones otherwise."""
    for s in SKILLS:
        if s.name == name:
            return s
    raise ValueError(f"unknown skill {name!r}; valid: {', '.join(SKILL_NAMES)}")


def episode_succeeds(skill: Skill, step_rewards: list[float]) -> bool:
    """DESIGN.md 5's success rule for one evaluation episode."""
    if not step_rewards:
        return False
    if skill.success_by_any_step:
        return max(step_rewards) >= skill.threshold
    return float(np.mean(step_rewards)) >= skill.threshold - 1e-9
