"""The static arena: a walled square with a few fixed obstacles.

This is the skill-learning world (DESIGN.md 3); every scenario is this arena
plus its own objects.  Coordinates are metres with the origin at the centre.
"""

from __future__ import annotations

import numpy as np

from gim.envs.sim import Box

WALL_THICKNESS = 0.1
#: The fixed obstacles of the static setup, the same in every run and scenario.
STATIC_OBSTACLES: tuple[tuple[tuple[float, float], tuple[float, float]], ...] = (
    ((1.2, 1.1), (0.3, 0.3)),
    ((-1.2, 1.0), (0.25, 0.5)),
    ((0.8, -1.3), (0.5, 0.2)),
    ((-0.3, 0.0), (0.2, 0.2)),
)


def arena_boxes(size: float, height: float) -> list[Box]:
    """The four walls and the fixed obstacles of a ``size`` x ``size`` arena."""
    h = size / 2.0
    t = WALL_THICKNESS / 2.0
    walls = [
        Box((0.0, h + t), (h + 2 * t, t), height, "wall"),
        Box((0.0, -h - t), (h + 2 * t, t), height, "wall"),
        Box((h + t, 0.0), (t, h), height, "wall"),
        Box((-h - t, 0.0), (t, h), height, "wall"),
    ]
    scale = size / 6.0
    obstacles = [Box((cx * scale, cy * scale), (hx, hy), height, "obstacle") for (cx, cy), (hx, hy) in STATIC_OBSTACLES]
    return walls + obstacles


def clearance(xy: np.ndarray, boxes: list[Box]) -> float:
    """Distance from a point to the nearest box (negative inside one)."""
    best = np.inf
    for b in boxes:
        dx = abs(xy[0] - b.center[0]) - b.half_extents[0]
        dy = abs(xy[1] - b.center[1]) - b.half_extents[1]
        outside = np.hypot(max(dx, 0.0), max(dy, 0.0))
        inside = min(max(dx, dy), 0.0)
        best = min(best, outside + inside)
    return float(best)


def sample_free_positions(
    rng: np.random.Generator,
    n: int,
    size: float,
    boxes: list[Box],
    taken: list[np.ndarray],
    margin: float,
    separation: float,
    max_tries: int = 10_000,
) -> list[np.ndarray]:
    """Draw ``n`` points at least ``margin`` from every box and ``separation`` apart.

    ``taken`` holds points that are already occupied (other objects, the start).
    Raises ``RuntimeError`` when the arena is too full to place them.
    """
    h = size / 2.0
    placed: list[np.ndarray] = []
    others = list(taken)
    for _ in range(n):
        for _try in range(max_tries):
            p = rng.uniform(-h + margin, h - margin, size=2)
            if clearance(p, boxes) < margin:
                continue
            if any(np.hypot(*(p - q)) < separation for q in others):
                continue
            placed.append(p)
            others.append(p)
            break
        else:
            raise RuntimeError(f"could not place {n} objects in a {size} m arena")
    return placed
