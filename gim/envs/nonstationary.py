"""Non-stationary layouts: every ``every`` episodes a fraction of the objects move.

DESIGN.md 4: every 100 episodes, 25 % of the scenario's objects (rounded up)
move to new random free positions.  The moves depend only on the layout seed
and the move's index, so run k of every method sees the same layouts and the
same moves, and the layout of any episode can be rebuilt directly (resume).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

MOVE_STREAM = 0x6D6F7665  # separates the moves' random stream from the layout's


def n_moved(n_objects: int, fraction: float) -> int:
    """How many objects move at each change: ``ceil(fraction * n)``, at most all."""
    return min(n_objects, math.ceil(fraction * n_objects - 1e-9))


def moves_before(episode: int, every: int) -> int:
    """How many layout changes have happened before episode ``episode`` (0-based) starts."""
    return max(0, int(episode)) // int(every)


def move_rng(layout_seed: int, move: int) -> np.random.Generator:
    """The random stream of the ``move``-th change (1-based) for a layout seed."""
    return np.random.default_rng([int(layout_seed), MOVE_STREAM, int(move)])


def layout_after_moves(
    initial: np.ndarray,
    movable: list[int],
    layout_seed: int,
    moves: int,
    fraction: float,
    resample: Callable[[np.random.Generator, int, list[np.ndarray]], list[np.ndarray]],
) -> np.ndarray:
    """Object positions after ``moves`` changes, starting from ``initial`` (n, 2).

    At each change ``n_moved(len(movable))`` of the movable objects, drawn
    without replacement, get new free positions from ``resample(rng, k, taken)``
    where ``taken`` are the positions of the objects that stay.
    """
    pos = np.array(initial, dtype=np.float64, copy=True)
    k = n_moved(len(movable), fraction)
    for m in range(1, moves + 1):
        rng = move_rng(layout_seed, m)
        chosen = [movable[i] for i in rng.choice(len(movable), size=k, replace=False)]
        staying = [pos[i] for i in range(len(pos)) if i not in chosen]
        for i, p in zip(chosen, resample(rng, k, staying), strict=True):
            pos[i] = p
    return pos
