"""The paper's generic skill set (Table "Generic skill set and dedicated reward functions").

Each reward is a small pure function of one step's :class:`SkillInput`: the
decoded wheel controls, the normalised rpm, the proximity distances, the
camera's view of the start obstacle, and what the robot actually did in the
step (its forward displacement and yaw change).  The table's conditions on
forces and directions are kept as written; a reward also needs the behaviour
the skill's name says, or the optimiser games it (zero force on equal wheels
is "equal forces" and stands still; an rpm reward is maximised by driving
straight).  The project's precise definitions (README, "The skills"):

* ``F_right ~ F_left`` means ``|F_right - F_left| <= 0.1 F_max``;
* ``rpm`` is the mean wheel speed normalised to [0, 1] by the maximum;
* zero force is not movement: a move needs a mean wheel force of at least
  ``FORCE_MIN`` and a forward displacement of at least ``V_MIN`` per step in
  its direction, a turn that force and a yaw change of at least ``YAW_MIN``
  per step of its sign;
* a quick skill is faster than its plain one: a plain skill's mean wheel
  speed is at most ``RPM_PLAIN_MAX``.  Quick forward and quick backward are
  rewarded by the rpm at a step with their plain skill's behaviour (the
  table's reward, from zero up: its optimum, full equal force, is a corner of
  the action box) and succeed at a mean of at least ``QUICK_SUCCESS``, a speed
  no plain move may reach.  The quick turns are rewarded by the rpm only above
  ``RPM_PLAIN_MAX`` (0 below; a mean of 0.5 succeeds): from zero up, the
  pivot on one wheel, the plain turn's corner, pays 0.5 and holds the learner
  (measured: docs/results.md, "Phase 1");
* bounce back gives -1 at a step where a proximity sensor reads under ``tau``
  (0.3 m) or the nearest obstacle is not yet ``BOUNCE_GAIN`` farther than at
  the episode's start: it must move away from the obstacle;
* turn around's reward is the heading change from the start as a share of
  150 degrees, 1 from 150 degrees on (the obstacle faced at the start is then
  behind); one step at 1 is a success.

Skill rewards version 2 (``SKILL_REWARDS_VERSION``, in every phase-1 run's
config hash and library manifest): version 1 rewarded quick forward and quick
backward only above ``RPM_PLAIN_MAX`` and turn around only from 150 degrees.
Those cliffs left learners that never reached the rewarded region with
nothing to climb (the default libraries' failing quick forwards stood still
or spun, their failing turn arounds turned 13-113 degrees).

Note: the table defines "turn right" as *more force on the right wheel* (and
"turn left" as more on the left), which on a differential drive turns the
robot counter-clockwise (yaw increasing).  It is followed here as written, and
the yaw sign a turn needs is the one those forces give: "turn right" turns
counter-clockwise, "turn left" clockwise.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

FORCE_TOLERANCE = 0.1  # |F_right - F_left| <= 0.1 F_max counts as equal
TAU = 0.3  # m, bounce back's distance
TURN_AROUND_DEG = 150.0
FORCE_MIN = 0.1  # of F_max: the least mean wheel force that drives (zero force only coasts)
V_MIN = 0.02  # m per control step (0.2 m/s): the least forward displacement that is movement
YAW_MIN = 0.05  # rad per control step (0.5 rad/s): the least yaw change that is a turn
RPM_PLAIN_MAX = 0.6  # a plain skill's mean wheel speed is at most this; the quick ones are rewarded by rpm
BOUNCE_GAIN = 0.1  # m: bounce back must leave the nearest obstacle this much farther than at the start
QUICK_SUCCESS = RPM_PLAIN_MAX + 0.05  # quick forward's and backward's evaluation episode succeeds at this mean
SKILL_REWARDS_VERSION = 2  # 2: quick forward's and backward's rpm from zero up, turn around's share of the turn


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
    forward: float = 0.0  # m: the step's displacement along the heading it started with (negative: backward)
    yaw_rate: float = 0.0  # rad: the step's change of heading (positive: counter-clockwise)
    start_nearest: float = 0.0  # m: the nearest proximity reading at the episode's start (bounce back)


def forces_equal(x: SkillInput, tol: float = FORCE_TOLERANCE) -> bool:
    """The table's ``F_right ~ F_left``."""
    return abs(x.force_right - x.force_left) <= tol + 1e-12


def both(x: SkillInput, direction: int) -> bool:
    """``D_right = D_left = direction``."""
    return x.dir_left == direction and x.dir_right == direction


def driven(x: SkillInput) -> bool:
    """The wheels are driven: a mean force of at least ``FORCE_MIN`` (with zero force the robot only coasts)."""
    return (x.force_left + x.force_right) / 2 >= FORCE_MIN - 1e-12


def moving(x: SkillInput, direction: int) -> bool:
    """The driven robot moved at least ``V_MIN`` in ``direction`` (+1 forward, -1 backward) in the step."""
    return driven(x) and direction * x.forward >= V_MIN


def turning(x: SkillInput, sign: int) -> bool:
    """The driven robot's heading changed by at least ``YAW_MIN`` with ``sign`` (+1 counter-clockwise)."""
    return driven(x) and sign * x.yaw_rate >= YAW_MIN


def plain(x: SkillInput) -> bool:
    """Not quick: the mean wheel speed is at most ``RPM_PLAIN_MAX``."""
    return x.rpm <= RPM_PLAIN_MAX + 1e-12


def move_forward(x: SkillInput) -> float:
    return 1.0 if forces_equal(x) and both(x, +1) and moving(x, +1) and plain(x) else 0.0


def move_backward(x: SkillInput) -> float:
    return 1.0 if forces_equal(x) and both(x, -1) and moving(x, -1) and plain(x) else 0.0


def turn_right(x: SkillInput) -> float:
    return 1.0 if x.force_right > x.force_left and both(x, +1) and turning(x, +1) and plain(x) else 0.0


def turn_left(x: SkillInput) -> float:
    return 1.0 if x.force_right < x.force_left and both(x, +1) and turning(x, -1) and plain(x) else 0.0


def quick_forward(x: SkillInput) -> float:
    return x.rpm if forces_equal(x) and both(x, +1) and moving(x, +1) else 0.0


def quick_backward(x: SkillInput) -> float:
    return x.rpm if forces_equal(x) and both(x, -1) and moving(x, -1) else 0.0


def quick(x: SkillInput) -> bool:
    """Faster than any plain skill may be: a mean wheel speed above ``RPM_PLAIN_MAX``."""
    return x.rpm > RPM_PLAIN_MAX + 1e-12


def quick_turn_right(x: SkillInput) -> float:
    return x.rpm if x.force_right > x.force_left and both(x, +1) and turning(x, +1) and quick(x) else 0.0


def quick_turn_left(x: SkillInput) -> float:
    return x.rpm if x.force_right < x.force_left and both(x, +1) and turning(x, -1) and quick(x) else 0.0


def bounce_back(x: SkillInput, tau: float = TAU) -> float:
    distances = np.asarray(x.distances)
    away = float(distances.min()) >= x.start_nearest + BOUNCE_GAIN
    return -1.0 if bool(np.any(distances < tau)) or not away else 0.0


def turn_around(x: SkillInput) -> float:
    return min(1.0, max(0.0, x.heading_change_deg) / TURN_AROUND_DEG)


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
    Skill("quick_forward", quick_forward, QUICK_SUCCESS),
    Skill("quick_backward", quick_backward, QUICK_SUCCESS),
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
