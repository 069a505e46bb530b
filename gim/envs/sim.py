"""The PyBullet simulation wrapper: one physics client per env instance.

Every env owns one :class:`Simulation`; nothing here touches PyBullet's global
default client, so several envs in one process never interfere.  The wrapper
knows bodies and their *object class* (wall, victim, ...), which the camera
turns into grey levels, and the collision groups that decide what collides
with what and what each kind of ray sees.
"""

from __future__ import annotations

import contextlib
import functools
import os
from dataclasses import dataclass

import numpy as np


@contextlib.contextmanager
def _quiet_stdout():
    """Silence the lines PyBullet's C code prints on import and connect."""
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no real file descriptors (e.g. captured by a test runner)
        yield
        return
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved:
            os.close(fd)


with _quiet_stdout():
    import pybullet
    from pybullet_utils.bullet_client import BulletClient as _BulletClient


class BulletClient(_BulletClient):
    """pybullet_utils' client, safe to delete half-made: a signal that stops its constructor before the
    connection leaves no ``_client``, and its ``__del__`` would then print an AttributeError at exit, after the
    run's own last line.  No client (-1) is the default until the connection is made."""

    _client = -1


# Collision groups (bit masks).  A body collides with another when
# (groupA & maskB) and (groupB & maskA); a ray hits a body when
# (body.group & ray_mask) and (1 & body.mask).
SOLID = 1  # walls and obstacles: block the robot, seen by sensors and camera
ZONE = 2  # scenario objects: the robot drives through them; the camera sees them
ROBOT = 4
FLOOR = 8

#: Object classes in a fixed order; the camera codes each as a grey level.
OBJECT_CLASSES: tuple[str, ...] = (
    "wall",
    "obstacle",
    "victim",
    "fire",
    "treasure",
    "gold",
    "gem",
    "enemy",
    "home",
)
#: How each object class is drawn, in the simulation and the pictures.
CLASS_RGBA: dict[str, tuple[float, float, float, float]] = {
    "wall": (0.6, 0.6, 0.6, 1),
    "obstacle": (0.45, 0.35, 0.25, 1),
    "victim": (0.95, 0.8, 0.6, 1),
    "fire": (0.9, 0.1, 0.1, 1),
    "treasure": (0.2, 0.7, 0.3, 1),
    "gold": (0.95, 0.8, 0.1, 1),
    "gem": (0.2, 0.4, 0.95, 1),
    "enemy": (0.3, 0.1, 0.4, 1),
    "home": (0.1, 0.5, 0.1, 1),
}
NO_CLASS = -1  # nothing hit (sky above the horizon, floor below it)


@dataclass(frozen=True)
class Box:
    """An axis-aligned, vertical-sided box standing on the floor."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    height: float
    object_class: str


class Simulation:
    """Owns one PyBullet client in DIRECT mode and the bodies in it."""

    def __init__(self, time_step: float, substeps: int) -> None:
        with _quiet_stdout():
            self.client = BulletClient(connection_mode=pybullet.DIRECT)
        self.substeps = int(substeps)
        self.client.setGravity(0.0, 0.0, -9.81)
        self.client.setTimeStep(float(time_step))
        # 10 solver iterations keep the wheel contacts stable at 1/40 s and cost
        # about half of the default 50
        self.client.setPhysicsEngineParameter(numSubSteps=0, numSolverIterations=10, deterministicOverlappingPairs=1)
        plane = self.client.createCollisionShape(pybullet.GEOM_PLANE)
        self.floor = self.client.createMultiBody(0.0, plane)
        self.client.setCollisionFilterGroupMask(self.floor, -1, FLOOR, -1)
        self.client.changeDynamics(self.floor, -1, lateralFriction=1.0)
        #: body id -> index into OBJECT_CLASSES (only bodies the camera sees)
        self.body_class: dict[int, int] = {}
        self._class_lut = np.full(1, NO_CLASS, dtype=np.int64)
        #: the same table shifted by one, NO_CLASS at both ends: ``[uid + 1]`` for a ray's hit (-1 is no hit), any
        #: id past the table clipped to its last entry
        self._hit_class = np.full(3, NO_CLASS, dtype=np.int64)
        # BulletClient's attribute lookup wraps every call in a new ``partial``; the rays call pybullet directly
        self._ray_test = functools.partial(pybullet.rayTestBatch, physicsClientId=self.client._client)

    # -- bodies ---------------------------------------------------------
    def add_box(self, box: Box, rgba: tuple[float, float, float, float], solid: bool) -> int:
        """Create a static box; ``solid`` ones block the robot, others are zones."""
        hx, hy = box.half_extents
        half = [hx, hy, box.height / 2.0]
        col = self.client.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = self.client.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=rgba)
        body = self.client.createMultiBody(0.0, col, vis, [box.center[0], box.center[1], box.height / 2.0])
        if solid:
            self.client.setCollisionFilterGroupMask(body, -1, SOLID, -1)
        else:
            self.client.setCollisionFilterGroupMask(body, -1, ZONE, SOLID)
        self.body_class[body] = OBJECT_CLASSES.index(box.object_class)
        self._class_lut = np.full(max(self.body_class) + 2, NO_CLASS, dtype=np.int64)
        for uid, cls in self.body_class.items():
            self._class_lut[uid] = cls
        self._hit_class = np.concatenate([[NO_CLASS], self._class_lut, [NO_CLASS]])
        return body

    def move_body(self, body: int, xy: tuple[float, float], z: float) -> None:
        """Teleport a static body (used for non-stationary moves and removals)."""
        self.client.resetBasePositionAndOrientation(body, [xy[0], xy[1], z], [0, 0, 0, 1])

    def load_urdf(self, path: str, position: list[float]) -> int:
        return self.client.loadURDF(path, position)

    # -- stepping and rays ---------------------------------------------
    def step(self) -> None:
        """Advance one control period (``substeps`` physics steps)."""
        for _ in range(self.substeps):
            self.client.stepSimulation()

    def cast_rays(self, origins: np.ndarray, ends: np.ndarray, mask: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cast rays in one batch; return (hit fraction in [0, 1], hit class, hit body id)."""
        hits = self._ray_test(origins.tolist(), ends.tolist(), collisionFilterMask=mask)
        # float64 (body ids are small integers, held exactly); (0, 2) for an empty batch
        pairs = np.array([(h[0], h[2]) for h in hits], dtype=np.float64).reshape(-1, 2)
        uid = pairs[:, 0].astype(np.int64)
        frac = np.where(uid >= 0, pairs[:, 1], 1.0)
        # classes_of(uid) for ids >= -1 (all a ray returns), by one lookup
        return frac, self._hit_class[np.minimum(uid + 1, len(self._hit_class) - 1)], uid

    def classes_of(self, uids: np.ndarray) -> np.ndarray:
        """Object class of each body id (NO_CLASS for the floor, robot and nothing)."""
        safe = np.clip(uids, 0, len(self._class_lut) - 1)
        return np.where((uids >= 0) & (uids < len(self._class_lut)), self._class_lut[safe], NO_CLASS)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.disconnect()
