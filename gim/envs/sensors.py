"""The 16 proximity sensors of the Pioneer's sonar rings, cast with ``rayTestBatch``.

Front ring at -90, -50, -30, -10, 10, 30, 50, 90 degrees, rear ring at 90, 130,
150, 170, -170, -150, -130, -90 degrees (0 = straight ahead, positive = to the
left).  Each ray starts on the body's outline and reaches ``range`` metres;
the reading is the hit distance over the range, so 1 means nothing within
range and 0 means touching.  Sensors see solid bodies (walls, obstacles) only:
scenario objects are zones the robot drives through.
"""

from __future__ import annotations

import numpy as np

from gim.envs.robot import BODY_LENGTH, BODY_WIDTH
from gim.envs.sim import SOLID, Simulation

FRONT_RING_DEG = (-90.0, -50.0, -30.0, -10.0, 10.0, 30.0, 50.0, 90.0)
REAR_RING_DEG = (90.0, 130.0, 150.0, 170.0, -170.0, -150.0, -130.0, -90.0)
SENSOR_ANGLES_DEG = FRONT_RING_DEG + REAR_RING_DEG
N_SENSORS = len(SENSOR_ANGLES_DEG)
_RING_OFFSET = 0.1  # the rings' centres sit 0.1 m ahead of / behind the body centre
INSET = 0.02  # rays start this far inside the outline, so touching a wall still reads 0


def _exit_distance(cx: float, dx: float, dy: float, hx: float, hy: float) -> float:
    """Distance from (cx, 0) along (dx, dy) to the outline of the box |x|<=hx, |y|<=hy."""
    ts = []
    if dx > 1e-9:
        ts.append((hx - cx) / dx)
    elif dx < -1e-9:
        ts.append((-hx - cx) / dx)
    if abs(dy) > 1e-9:
        ts.append(hy / abs(dy))
    return min(ts)


def sensor_layout() -> tuple[np.ndarray, np.ndarray]:
    """Sensor origins (on the body outline) and unit directions in the robot frame, (16, 2) each."""
    hx, hy = BODY_LENGTH / 2.0, BODY_WIDTH / 2.0
    origins, dirs = [], []
    for k, deg in enumerate(SENSOR_ANGLES_DEG):
        cx = _RING_OFFSET if k < len(FRONT_RING_DEG) else -_RING_OFFSET
        th = np.deg2rad(deg)
        d = np.array([np.cos(th), np.sin(th)])
        t = _exit_distance(cx, d[0], d[1], hx, hy)
        origins.append(np.array([cx, 0.0]) + t * d)
        dirs.append(d)
    return np.array(origins), np.array(dirs)


def to_world(points: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    """Rotate robot-frame 2-D points (or directions, with x = y = 0) into the world."""
    c, s = np.cos(yaw), np.sin(yaw)
    return points @ np.array([[c, s], [-s, c]]) + np.array([x, y])


class ProximitySensors:
    """Casts the 16 sonar rays for a robot pose and returns readings in [0, 1]."""

    def __init__(self, sim: Simulation, range_m: float, height: float) -> None:
        self.sim = sim
        self.range = float(range_m)
        self.height = float(height)
        self._origins, self._dirs = sensor_layout()

    def rays(self, pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
        """World-frame ray starts and ends (16, 3) for a pose (x, y, yaw)."""
        x, y, yaw = pose
        dirs = to_world(self._dirs, 0.0, 0.0, yaw)
        start = to_world(self._origins, x, y, yaw) - INSET * dirs
        end = start + (self.range + INSET) * dirs
        z = np.full((N_SENSORS, 1), self.height)
        return np.hstack([start, z]), np.hstack([end, z])

    def read(self, pose: tuple[float, float, float]) -> np.ndarray:
        """Readings in [0, 1]: hit distance / range, 1 where nothing is in range."""
        start, end = self.rays(pose)
        frac, _, _ = self.sim.cast_rays(start, end, SOLID)
        dist = frac * (self.range + INSET) - INSET
        return np.minimum(np.maximum(dist / self.range, 0.0), 1.0)  # np.clip's values, without its dispatch
