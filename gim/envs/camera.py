"""The robot's 64 x 64 front camera, with two backends that give the same picture.

* ``raycast`` (default): one horizontal ray per image column from
  ``rayTestBatch``.  Every body in these arenas is a vertical-sided box of the
  same height standing on the floor and taller than the camera, so the nearest
  hit in a column fixes that whole column of the picture: the object spans the
  rows whose line of sight meets it between the floor and its top; above is
  sky, below is floor.
* ``tiny``: PyBullet's TinyRenderer, whose segmentation mask gives the visible
  body per pixel (for checking the raycast picture and for videos).

Pixels are grey levels that code the object class (see :func:`class_grey`).
Observation formats: ``image`` (the paper's: 64 x 64 flattened to 4096
values) and ``compact`` (per column: normalised depth and class grey, 128
values), which carries the same information.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gim.envs.sensors import to_world
from gim.envs.sim import NO_CLASS, OBJECT_CLASSES, SOLID, ZONE, Simulation, pybullet

SKY_GREY = 0.0
FLOOR_GREY = 0.1
CAMERA_FORWARD = 0.2  # metres ahead of the body centre
BACKENDS = ("raycast", "tiny")
FORMATS = ("compact", "image")


def class_grey(cls: np.ndarray) -> np.ndarray:
    """Grey level in (0.2, 1] of each object class index; 0 (sky) for NO_CLASS."""
    cls = np.asarray(cls)
    grey = 0.2 + 0.8 * (cls + 1) / len(OBJECT_CLASSES)
    return np.where(cls == NO_CLASS, SKY_GREY, grey)


@dataclass
class CameraFrame:
    """One camera reading: per column the perpendicular depth (m) and object class."""

    depth: np.ndarray  # (W,), max_depth where nothing is hit
    cls: np.ndarray  # (W,), NO_CLASS where nothing is hit
    body: np.ndarray  # (W,), body id seen in each column, -1 where nothing
    image: np.ndarray | None = None  # (H, W) grey picture when the backend renders one


def focal_px(size: int, fov_deg: float) -> float:
    """Pinhole focal length in pixels for a square image."""
    return (size / 2.0) / np.tan(np.deg2rad(fov_deg) / 2.0)


def column_angles(size: int, fov_deg: float) -> np.ndarray:
    """Heading offset (rad, positive = left) of each pixel column's centre."""
    u = np.arange(size) + 0.5 - size / 2.0
    return -np.arctan(u / focal_px(size, fov_deg))


def picture(frame: CameraFrame, size: int, fov_deg: float, height: float, object_height: float) -> np.ndarray:
    """The (size, size) grey picture that a per-column (depth, class) reading implies."""
    f = focal_px(size, fov_deg)
    v = (np.arange(size) + 0.5 - size / 2.0)[:, None]  # rows, positive downwards
    z = frame.depth[None, :]
    h = height - v * z / f  # world height seen at each pixel centre
    hit = (frame.cls != NO_CLASS)[None, :]
    on_object = hit & (h >= 0.0) & (h <= object_height)
    below = np.broadcast_to(v > 0, (size, size))
    img = np.where(below, FLOOR_GREY, SKY_GREY)
    img = np.where(on_object, np.broadcast_to(class_grey(frame.cls)[None, :], (size, size)), img)
    return img.astype(np.float32)


class Camera:
    """The front camera of a robot in a :class:`Simulation`."""

    def __init__(
        self,
        sim: Simulation,
        backend: str,
        fmt: str,
        size: int,
        fov_deg: float,
        height: float,
        max_depth: float,
        object_height: float,
        bound: float | None = None,
    ) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown camera backend {backend!r}; valid: {', '.join(BACKENDS)}")
        if fmt not in FORMATS:
            raise ValueError(f"unknown camera format {fmt!r}; valid: {', '.join(FORMATS)}")
        self.sim = sim
        self.backend = backend
        self.format = fmt
        self.size = int(size)
        self.fov_deg = float(fov_deg)
        self.height = float(height)
        self.max_depth = float(max_depth)
        self.object_height = float(object_height)
        #: rays end where they leave the square |x|, |y| <= bound (the walls' outside):
        #: in a walled arena every ray hits a wall before that, and short rays are cheap
        self.bound = bound
        ang = column_angles(self.size, self.fov_deg)
        self._ang = ang
        self._cos = np.cos(ang)
        self._near = 0.02
        self._proj = pybullet.computeProjectionMatrixFOV(self.fov_deg, 1.0, self._near, self.max_depth)

    @property
    def dim(self) -> int:
        """Length of the camera part of the observation."""
        return 2 * self.size if self.format == "compact" else self.size * self.size

    def frame(self, pose: tuple[float, float, float]) -> CameraFrame:
        """Read the camera at a robot pose (x, y, yaw)."""
        return self._raycast(pose) if self.backend == "raycast" else self._tiny(pose)

    def observation(self, frame: CameraFrame) -> np.ndarray:
        """The camera part of the observation, values in [0, 1]."""
        if self.format == "compact":
            depth = np.where(frame.cls == NO_CLASS, 1.0, frame.depth / self.max_depth)
            depth = np.minimum(np.maximum(depth, 0.0), 1.0)  # np.clip's values, without its dispatch
            return np.concatenate([depth, class_grey(frame.cls)]).astype(np.float32)
        return self.image(frame).reshape(-1)

    def image(self, frame: CameraFrame) -> np.ndarray:
        """The (size, size) grey picture of a frame."""
        if frame.image is not None:
            return frame.image
        return picture(frame, self.size, self.fov_deg, self.height, self.object_height)

    def _eye(self, pose: tuple[float, float, float]) -> np.ndarray:
        x, y, yaw = pose
        return to_world(np.array([[CAMERA_FORWARD, 0.0]]), x, y, yaw)[0]

    def _ray_lengths(self, eye: np.ndarray, heading: np.ndarray) -> np.ndarray:
        """Per column: the ray length reaching max_depth ahead, cut at the bound."""
        length = self.max_depth / self._cos
        if self.bound is not None:
            with np.errstate(divide="ignore"):
                for k in (0, 1):
                    d = heading[:, k]
                    t = (np.where(d >= 0, self.bound, -self.bound) - eye[k]) / np.abs(d) * np.sign(d)
                    length = np.minimum(length, np.where(np.abs(d) > 1e-12, t, np.inf))
        return length

    def _raycast(self, pose: tuple[float, float, float]) -> CameraFrame:
        eye = self._eye(pose)
        th = pose[2] + self._ang
        heading = np.stack([np.cos(th), np.sin(th)], axis=1)
        length = self._ray_lengths(eye, heading)
        rays = np.empty((2, self.size, 3))
        rays[0, :, :2] = eye
        rays[1, :, :2] = eye + heading * length[:, None]
        rays[:, :, 2] = self.height
        frac, cls, uid = self.sim.cast_rays(rays[0], rays[1], SOLID | ZONE)
        depth = np.where(cls != NO_CLASS, frac * length * self._cos, self.max_depth)
        return CameraFrame(depth=depth, cls=cls, body=np.where(cls != NO_CLASS, uid, -1))

    def _tiny(self, pose: tuple[float, float, float]) -> CameraFrame:
        eye = self._eye(pose)
        yaw = pose[2]
        target = eye + np.array([np.cos(yaw), np.sin(yaw)])
        view = pybullet.computeViewMatrix([eye[0], eye[1], self.height], [target[0], target[1], self.height], [0, 0, 1])
        _, _, _, depth_buf, seg = self.sim.client.getCameraImage(
            self.size, self.size, view, self._proj, renderer=pybullet.ER_TINY_RENDERER
        )
        seg = np.asarray(seg, dtype=np.int64).reshape(self.size, self.size)
        d = np.asarray(depth_buf, dtype=np.float64).reshape(self.size, self.size)
        far, near = self.max_depth, self._near
        z = far * near / (far - (far - near) * d)
        cls_px = self.sim.classes_of(seg)
        v = (np.arange(self.size) + 0.5 - self.size / 2.0)[:, None]
        below = np.broadcast_to(v > 0, cls_px.shape)
        img = np.where(below, FLOOR_GREY, SKY_GREY)
        img = np.where(cls_px != NO_CLASS, class_grey(cls_px), img).astype(np.float32)
        row = self.size // 2  # the row just below the horizon
        cls = cls_px[row]
        depth = np.where(cls != NO_CLASS, z[row], self.max_depth)
        body = np.where(cls != NO_CLASS, seg[row], -1)
        return CameraFrame(depth=depth, cls=cls, body=body, image=img)
