"""The behaviour check of a skill library (``gim skills check``): does each skill do what its name says?

Each skill drives the robot for ``steps`` control steps from ``poses`` start poses of its own training env
(seeded: bounce back and turn around start facing an obstacle closer than tau, the others where the arena
starts the robot).  Measured per start pose: the forward displacement and the yaw change per step (their
means), the mean wheel speed (rpm), the largest heading change from the start and the change of the distance
to the nearest obstacle (the nearest proximity reading, end minus start).  The medians over the poses are
compared with thresholds (:data:`CRITERIA`, the README's table); they use the constants of the rewards
(:mod:`gim.skills.rewards`), so a skill that stands still, or one that drives straight when it should turn,
fails.  The skill line's ``behaviour`` order (:func:`behaviour_order`) is built from the same measurements.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from gim.skills.rewards import BOUNCE_GAIN, SKILL_NAMES, TURN_AROUND_DEG, V_MIN, YAW_MIN

POSES = 12  # start poses per skill (at least 12)
STEPS = 20  # control steps per start pose


@dataclass
class Behaviour:
    """One skill's medians over the start poses."""

    forward: float  # m per control step (negative: backward)
    yaw: float  # rad per control step (positive: counter-clockwise)
    rpm: float  # mean wheel speed / maximum
    heading_change_deg: float  # the largest |heading - start heading| within the probe
    nearest_gain: float  # m: nearest proximity reading at the end minus at the start


def probe(library, skill: str, env_cfg=None, tau: float = 0.3, poses: int = POSES, steps: int = STEPS) -> Behaviour:
    """Drive ``skill`` from ``poses`` seeded start poses of its training env; its :class:`Behaviour`."""
    from gim.skills.env import SkillEnv, step_motion, wrap_angle

    env = SkillEnv(skill, env_cfg, tau)
    rows = []
    try:
        for k in range(int(poses)):
            obs, _ = env.reset(seed=int(k))
            arena = env.arena
            start, nearest0 = arena.pose, float(arena.last_sensors.min() * arena.sensors.range)
            fwd, yaw, rpm, turned = [], [], [], 0.0
            for _ in range(int(steps)):
                before = arena.pose
                obs, _, terminated, truncated, info = env.step(library.act(skill, obs))
                f, y = step_motion(before, arena.pose)
                fwd.append(f)
                yaw.append(y)
                rpm.append(float(info["rpm"]))
                turned = max(turned, abs(wrap_angle(arena.pose[2] - start[2])))
                if terminated or truncated:
                    break
            nearest = float(arena.last_sensors.min() * arena.sensors.range)
            rows.append((np.mean(fwd), np.mean(yaw), np.mean(rpm), np.rad2deg(turned), nearest - nearest0))
    finally:
        env.close()
    med = np.median(np.array(rows), axis=0)
    return Behaviour(*(float(v) for v in med))


RPM_MARGIN = 0.05  # a quick skill's rpm must exceed its plain one's by at least this

#: skill -> (what it must do, in the README's words; the test on its and the other skills' behaviours)
CRITERIA: dict[str, tuple[str, Callable[[dict[str, Behaviour]], bool]]] = {
    "move_forward": (f"forward >= {V_MIN} m/step", lambda b: b["move_forward"].forward >= V_MIN),
    "move_backward": (f"forward <= -{V_MIN} m/step", lambda b: b["move_backward"].forward <= -V_MIN),
    "turn_right": (
        f"yaw >= {YAW_MIN} rad/step (the table's: counter-clockwise)",
        lambda b: b["turn_right"].yaw >= YAW_MIN,
    ),
    "turn_left": (f"yaw <= -{YAW_MIN} rad/step (the table's: clockwise)", lambda b: b["turn_left"].yaw <= -YAW_MIN),
    "quick_forward": (
        f"forward >= {V_MIN} m/step and rpm >= move forward's + {RPM_MARGIN}",
        lambda b: b["quick_forward"].forward >= V_MIN and b["quick_forward"].rpm >= b["move_forward"].rpm + RPM_MARGIN,
    ),
    "quick_backward": (
        f"forward <= -{V_MIN} m/step and rpm >= move backward's + {RPM_MARGIN}",
        lambda b: (
            b["quick_backward"].forward <= -V_MIN and b["quick_backward"].rpm >= b["move_backward"].rpm + RPM_MARGIN
        ),
    ),
    "quick_turn_right": (
        f"yaw >= {YAW_MIN} rad/step and rpm >= turn right's + {RPM_MARGIN}",
        lambda b: (
            b["quick_turn_right"].yaw >= YAW_MIN and b["quick_turn_right"].rpm >= b["turn_right"].rpm + RPM_MARGIN
        ),
    ),
    "quick_turn_left": (
        f"yaw <= -{YAW_MIN} rad/step and rpm >= turn left's + {RPM_MARGIN}",
        lambda b: b["quick_turn_left"].yaw <= -YAW_MIN and b["quick_turn_left"].rpm >= b["turn_left"].rpm + RPM_MARGIN,
    ),
    "bounce_back": (
        f"nearest obstacle >= {BOUNCE_GAIN} m farther at the end",
        lambda b: b["bounce_back"].nearest_gain >= BOUNCE_GAIN,
    ),
    "turn_around": (
        f"heading turned >= {TURN_AROUND_DEG:g} degrees",
        lambda b: b["turn_around"].heading_change_deg >= TURN_AROUND_DEG,
    ),
}


def check_library(library, env_cfg=None, tau: float = 0.3, poses: int = POSES, steps: int = STEPS) -> dict:
    """Every skill's behaviour and verdict: ``{skill: {"behaviour": {...}, "criterion": str, "passed": bool}}``
    (skills the library lacks are left out, and a criterion needing a missing one fails)."""
    names = [n for n in SKILL_NAMES if n in library.names]
    behaviours = {n: probe(library, n, env_cfg, tau, poses, steps) for n in names}
    out = {}
    for n in names:
        text, test = CRITERIA[n]
        try:
            passed = bool(test(behaviours))
        except KeyError:
            passed = False
        out[n] = {"behaviour": asdict(behaviours[n]), "criterion": text, "passed": passed}
    return out


def behaviour_order(check: dict) -> list[str]:
    """The skill line ordered so that neighbours behave alike, idle skills (failing the check) dropped.

    Each passing skill is a point ``(forward / V_MIN, yaw / YAW_MIN)``; the points are ordered by their angle
    around the origin (backward, turning one way, forward, turning the other way, ...), and the circle is cut
    at its widest gap, so the two ends of the line are the least alike.  Fewer than two passing skills: every
    skill in the table's order.
    """
    ok = [n for n in SKILL_NAMES if n in check and check[n]["passed"]]
    if len(ok) < 2:
        return [n for n in SKILL_NAMES if n in check]
    ang = {
        n: float(np.arctan2(check[n]["behaviour"]["yaw"] / YAW_MIN, check[n]["behaviour"]["forward"] / V_MIN))
        for n in ok
    }
    ring = sorted(ok, key=lambda n: (ang[n], SKILL_NAMES.index(n)))
    gaps = [(ang[ring[(i + 1) % len(ring)]] - ang[ring[i]]) % (2 * np.pi) for i in range(len(ring))]
    cut = int(np.argmax(gaps))
    return ring[cut + 1 :] + ring[: cut + 1]


def format_check(check: dict) -> str:
    """The check as a table (one line per skill)."""
    lines = [
        f"{'skill':18s} {'fwd m/step':>10s} {'yaw rad/step':>12s} {'rpm':>5s} {'turned':>7s} {'away m':>7s}  result"
    ]
    for n, r in check.items():
        b = r["behaviour"]
        lines.append(
            f"{n:18s} {b['forward']:10.3f} {b['yaw']:12.3f} {b['rpm']:5.2f} {b['heading_change_deg']:7.1f} "
            f"{b['nearest_gain']:7.2f}  {'pass' if r['passed'] else 'FAIL'} ({r['criterion']})"
        )
    passed = sum(r["passed"] for r in check.values())
    lines.append(f"{passed} of {len(check)} skills pass")
    return "\n".join(lines)
