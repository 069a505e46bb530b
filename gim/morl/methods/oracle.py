"""The ceiling of the comparison (not the paper's, not a learner): a scripted planner that knows the objects.

It plays only the test phase, on the same seeds, layouts and preferences as every method, through the same
recorder (so the same protocol episodes, start poses and random events).  Each control step it:

1. plans on a 5 cm grid of the arena (:class:`GridPlanner`): the walls and boxes, and every scenario pillar
   but its target, grown by the robot's clearance; the zones that cost reward (SAR's fire squares, RG's enemy
   areas) are avoided too, unless no path exists without crossing one.  The path lengths are geodesic
   distances from SciPy's Dijkstra on the grid's 8-neighbour graph;
2. picks its target by the scalarised value it can still reach in the time left (:data:`GOALS`, per
   scenario): on TS the treasure of largest ``w . [-steps, value]`` (or none, if waiting out the episode is
   better); on SAR the nearest victim it can still reach; on RG the nearest resource while there is time to
   bring it home, else home;
3. drives there with a heading controller in the env's own four controls (:func:`heading_action`).

Its score bounds what a learner could reach with this robot, and the report's normalised score is
``(method - best floor) / (oracle - best floor)``.
"""

from __future__ import annotations

import numpy as np

from gim.errors import UserError
from gim.morl.methods.base import TEST_STREAM, Floor, play
from gim.runs import stream_seed

CELL = 0.05  # m, the planning grid
CLEARANCE = 0.30  # m, the robot's half diagonal: how far its centre keeps from a wall or a box
PILLAR_HALF = 0.15  # m, a scenario object's half side (``env.arena.object_half_size``)
ZONE_MARGIN = 0.1  # m kept from a zone that costs reward
SPEED = 0.09  # m per control step at full force (measured: 0.094)
TURN_RATE = 0.4  # rad per control step, spinning in place
LOOKAHEAD = 6  # grid cells ahead on the path: the waypoint the controller steers to


class GridPlanner:
    """Geodesic distances to a goal over the free cells of the arena for the robot's centre."""

    def __init__(self, env, avoid: list[tuple[str, np.ndarray, float]], ignore: set[int]) -> None:
        from scipy.sparse import coo_matrix

        half = float(env.cfg.arena.size) / 2
        self.origin, self.n = -half, int(round(2 * half / CELL))
        c = self.origin + (np.arange(self.n) + 0.5) * CELL
        self.xs, self.ys = np.meshgrid(c, c, indexing="ij")
        free = np.ones((self.n, self.n), dtype=bool)
        for b in env.boxes:
            (cx, cy), (hx, hy) = b.center, b.half_extents
            free &= ~((np.abs(self.xs - cx) <= hx + CLEARANCE) & (np.abs(self.ys - cy) <= hy + CLEARANCE))
        pillar = float(getattr(env.cfg.arena, "object_half_size", PILLAR_HALF))
        for i, o in enumerate(env.objects):
            if o.present and i not in ignore and o.kind != "home":
                free &= ~(
                    (np.abs(self.xs - o.xy[0]) <= pillar + CLEARANCE)
                    & (np.abs(self.ys - o.xy[1]) <= pillar + CLEARANCE)
                )
        for shape, center, size in avoid:
            free &= ~self._inside(shape, center, size + ZONE_MARGIN)
        self.free = free
        idx = np.arange(self.n * self.n).reshape(self.n, self.n)
        rows, cols, costs = [], [], []
        n = self.n
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):  # each undirected 8-neighbour edge once
            j0, j1 = max(0, -dy), n - max(0, dy)
            src, dst = (slice(0, n - dx), slice(j0, j1)), (slice(dx, n), slice(j0 + dy, j1 + dy))
            both = free[src] & free[dst]
            rows.append(idx[src][both])
            cols.append(idx[dst][both])
            costs.append(np.full(int(both.sum()), CELL * float(np.hypot(dx, dy))))
        r, cc, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(costs)
        self.graph = coo_matrix((w, (r, cc)), shape=(self.n * self.n, self.n * self.n)).tocsr()

    def _inside(self, shape: str, center: np.ndarray, size: float) -> np.ndarray:
        if shape == "square":
            return (np.abs(self.xs - center[0]) <= size) & (np.abs(self.ys - center[1]) <= size)
        return np.hypot(self.xs - center[0], self.ys - center[1]) <= size

    def cell(self, xy) -> tuple[int, int]:
        i = int(np.clip((xy[0] - self.origin) // CELL, 0, self.n - 1))
        j = int(np.clip((xy[1] - self.origin) // CELL, 0, self.n - 1))
        return i, j

    def distances(self, goal: np.ndarray, radius: float) -> np.ndarray:
        """Geodesic distance (m) of every cell to the free cells within ``radius`` of ``goal`` (inf: none)."""
        from scipy.sparse.csgraph import dijkstra

        near = self.free & (np.hypot(self.xs - goal[0], self.ys - goal[1]) <= radius)
        if not near.any():
            return np.full((self.n, self.n), np.inf)
        dist = dijkstra(self.graph, directed=False, indices=np.flatnonzero(near), min_only=True)
        return dist.reshape(self.n, self.n)

    def waypoint(self, dist: np.ndarray, xy) -> np.ndarray | None:
        """The point ``LOOKAHEAD`` cells down the distance map from ``xy`` (None: no path from here)."""
        i, j = self.nearest_free(xy)
        if i is None or not np.isfinite(dist[i, j]):
            return None
        for _ in range(LOOKAHEAD):
            best = (dist[i, j], i, j)
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    a, b = i + di, j + dj
                    if 0 <= a < self.n and 0 <= b < self.n and dist[a, b] < best[0]:
                        best = (dist[a, b], a, b)
            if best[1:] == (i, j):
                break
            i, j = best[1], best[2]
        return np.array([self.xs[i, j], self.ys[i, j]])

    def nearest_free(self, xy) -> tuple[int | None, int | None]:
        """The robot's cell, or the nearest free one when it stands on a grown obstacle's margin."""
        i, j = self.cell(xy)
        if self.free[i, j]:
            return i, j
        cand = np.argwhere(self.free)
        if not len(cand):
            return None, None
        k = int(np.argmin((cand[:, 0] - i) ** 2 + (cand[:, 1] - j) ** 2))
        return int(cand[k, 0]), int(cand[k, 1])

    def path_length(self, dist: np.ndarray, xy) -> float:
        i, j = self.nearest_free(xy)
        return float("inf") if i is None else float(dist[i, j])


def heading_action(pose, target) -> np.ndarray:
    """The four wheel controls that steer towards ``target``: spin in place when the heading is off by more
    than 0.6 rad, else full speed with the outer wheel faster in proportion to the heading error."""
    x, y, yaw = pose
    e = float((np.arctan2(target[1] - y, target[0] - x) - yaw + np.pi) % (2 * np.pi) - np.pi)
    if abs(e) > 0.6:  # spin: the wheels at equal force in opposite directions
        return np.array([1.0, 1.0, -1.0 if e > 0 else 1.0, 1.0 if e > 0 else -1.0], dtype=np.float32)
    left, right = np.clip(1.0 - 2.0 * e, 0.0, 1.0), np.clip(1.0 + 2.0 * e, 0.0, 1.0)
    return np.array([2 * left - 1, 2 * right - 1, 1.0, 1.0], dtype=np.float32)


def steps_to(length: float, pose, target) -> float:
    """Control steps to drive ``length`` m towards ``target`` (with the turn to face it first)."""
    x, y, yaw = pose
    e = abs(float((np.arctan2(target[1] - y, target[0] - x) - yaw + np.pi) % (2 * np.pi) - np.pi))
    return length / SPEED + e / TURN_RATE + 2.0


class Plan:
    """Distance maps per target, rebuilt when the objects present change."""

    def __init__(self, env, avoid_kinds: dict[str, tuple[str, float]]) -> None:
        self.env = env
        self.avoid_kinds = avoid_kinds
        self.key = None
        self.maps: dict[tuple, np.ndarray] = {}
        self.grids: dict[tuple[int, bool], GridPlanner] = {}

    def _planner(self, target: int, zones: bool) -> GridPlanner:
        env = self.env
        key = (tuple(o.present for o in env.objects), env.layout_hash)
        if key != self.key:
            self.key, self.maps, self.grids = key, {}, {}
        if (target, zones) not in self.grids:
            avoid = [
                (shape, o.xy, size)
                for o in env.objects
                if zones and o.present and o.kind in self.avoid_kinds
                for shape, size in [self.avoid_kinds[o.kind]]
            ]
            self.grids[(target, zones)] = GridPlanner(env, avoid, {target})
        return self.grids[(target, zones)]

    def distance_map(self, target: int, goal: np.ndarray, radius: float) -> tuple[GridPlanner, np.ndarray]:
        """The target's distance map avoiding the zones, or crossing them where no path avoids them."""
        for zones in (True, False):
            grid = self._planner(target, zones)
            k = (target, radius, zones)
            if k not in self.maps:
                self.maps[k] = grid.distances(goal, radius)
            if np.isfinite(grid.path_length(self.maps[k], self.env.pose[:2])) or not zones:
                return grid, self.maps[k]
        raise AssertionError("unreachable")

    def length(self, target: int, goal, radius: float) -> float:
        grid, dist = self.distance_map(target, goal, radius)
        return grid.path_length(dist, self.env.pose[:2])

    def act(self, target: int, goal, radius: float) -> np.ndarray:
        grid, dist = self.distance_map(target, goal, radius)
        w = grid.waypoint(dist, self.env.pose[:2])
        return heading_action(self.env.pose, goal if w is None else w)


STAND_STILL = np.array([-1.0, -1.0, 1.0, 1.0], dtype=np.float32)  # zero force on both wheels


def ts_goal(env, plan: Plan, w: np.ndarray):
    """TS: the treasure of largest ``w . [-steps, value]`` in the time left, or none (wait out the episode)."""
    c = env.scenario.cfg
    left = int(env.cfg.sim.episode_steps) - int(env.t)
    best, best_value = None, float(np.dot(w, [c.time_penalty * left, 0.0]))
    for i, o in enumerate(env.objects):
        if o.kind != "treasure" or not o.present:
            continue
        radius = c.reach_radius - 0.05
        steps = steps_to(plan.length(i, o.xy, radius), env.pose, o.xy)
        if steps > left:
            continue
        value = float(np.dot(w, [c.time_penalty * steps, o.value]))
        if value > best_value:
            best, best_value = (i, o.xy, radius), value
    return best


def sar_goal(env, plan: Plan, w: np.ndarray):
    """SAR: the nearest victim not yet detected that can be reached in the time left (fire zones avoided)."""
    c = env.scenario.cfg
    left = int(env.cfg.sim.episode_steps) - int(env.t)
    if w[0] <= 0:
        return None  # victims are worth nothing under this preference; standing still enters no fire
    options = []
    for i, o in enumerate(env.objects):
        if o.kind == "victim" and o.present and i not in env.scenario.detected:
            radius = c.detect_radius - 0.05
            steps = steps_to(plan.length(i, o.xy, radius), env.pose, o.xy)
            if steps <= left:
                options.append((steps, i, o.xy, radius))
    return min(options, key=lambda t: t[0])[1:] if options else None


def rg_goal(env, plan: Plan, w: np.ndarray):
    """RG: the nearest resource while there is time to bring it home, else home (enemy areas avoided)."""
    c = env.scenario.cfg
    left = int(env.cfg.sim.episode_steps) - int(env.t)
    if w[0] <= 0:
        return None  # resources are worth nothing: standing at home risks no attack
    home_i = next(i for i, o in enumerate(env.objects) if o.kind == "home")
    home = env.objects[home_i].xy
    options = []
    for i, o in enumerate(env.objects):
        if o.kind in ("gold", "gem") and o.present:
            radius = c.pickup_radius - 0.05
            there = steps_to(plan.length(i, o.xy, radius), env.pose, o.xy)
            back = steps_to(float(np.hypot(*(o.xy - home))), (o.xy[0], o.xy[1], 0.0), home)
            if there + back <= left:
                options.append((there, i, o.xy, radius))
    if options:
        return min(options, key=lambda t: t[0])[1:]
    if env.scenario.carried:
        return home_i, home, c.home_radius - 0.1
    return None


#: scenario name -> (its goal function, the kinds of object whose zones it avoids: kind -> (shape, size key))
GOALS = {
    "ts": (ts_goal, {}),
    "sar": (sar_goal, {"fire": ("square", "fire_half_size")}),
    "rg": (rg_goal, {"enemy": ("circle", "enemy_radius")}),
}


class Oracle(Floor):
    """The scripted planner of :mod:`gim.morl.methods.oracle`: no training phase, the test phase only."""

    name = "oracle"

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        super().__init__(cfg, env, seed, library, device)
        scen = str(cfg.scenario.name)
        if scen not in GOALS:
            raise UserError(f"the oracle has no planner for scenario '{scen}'; it plans for {', '.join(GOALS)}")
        self.goal, kinds = GOALS[scen]
        sc = cfg.scenario
        self.avoid = {k: (shape, float(sc[key])) for k, (shape, key) in kinds.items()}

    def test_block(self, preference, episodes, block):
        w = np.asarray(preference, dtype=np.float64)
        env = self.recorder.unwrapped
        env.rebuild()
        self.recorder.pop()
        plan = Plan(env, self.avoid)

        def act(obs):
            g = self.goal(env, plan, w)
            return STAND_STILL if g is None else plan.act(*g)

        play(self.recorder, act, [stream_seed(self.seed, TEST_STREAM, block, e) for e in range(episodes)])
        return self.recorder.pop()
