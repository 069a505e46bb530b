"""Clips of episodes for people: top-down frames with the robot's trail, written as MP4 or GIF.

:class:`ClipRecorder` sits on an env (a gim env, or a wrapper of one) and
draws a frame with :func:`gim.envs.render.top_down_rgb` at the first step
and then every ``every`` steps (and at the episode's last step): the layout,
the robot and its sensor rays, the trail of its past positions, the step and
the return so far in the top-left corner, and a caption the caller sets
before a step (``recorder.caption``, e.g. the skill being run).
:func:`write_clip` encodes the frames with imageio (its ffmpeg plugin for
MP4, Pillow for GIF) into a temporary file beside the target and renames it
at the end, so a failed or killed write leaves no half-written clip.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from gim.errors import UserError

FORMATS = (".mp4", ".gif")
FRAME_INCHES = 3.0  # 3 inches at 80 dpi: 240 x 240 pixels, a multiple of ffmpeg's 16-pixel macro blocks
FRAME_DPI = 80
DEFAULT_EVERY = 2  # a frame every 2 control steps: a 150-step episode is 76 frames
DEFAULT_FPS = 10  # 10 frames per second: twice real time at every=2 (a control step is 0.1 s)


def frames_expected(steps: int, every: int) -> int:
    """How many frames :class:`ClipRecorder` draws for an episode of ``steps`` steps."""
    return steps // every + 1 + (1 if steps % every else 0)


def check_video_path(path: str | Path, what: str = "--video") -> Path:
    """Refuse, before any work, a clip file of an unknown kind or in a folder that cannot be written."""
    from gim.runs import check_writable

    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise UserError(f"{what} {path}: a clip is .mp4 or .gif (got '{path.suffix or path.name}')")
    if path.is_dir():
        raise UserError(f"{what} {path} is a folder; give a file name ending in .mp4 or .gif")
    check_writable(path.parent, f"{what} folder")
    return path


def check_size(size: int, what: str = "--size") -> float:
    """A clip's frame side in pixels (a multiple of 16, ffmpeg's macro block, from 160 to 1024) as the inches a
    :class:`ClipRecorder` draws at ``FRAME_DPI``; UserError otherwise."""
    if not (160 <= size <= 1024 and size % 16 == 0):
        raise UserError(f"{what} must be a multiple of 16 from 160 to 1024 pixels (got {size})")
    return size / FRAME_DPI


def check_every(every: int, what: str = "--every") -> int:
    if int(every) < 1:
        raise UserError(f"{what} must be at least 1 (got {every})")
    return int(every)


def named_return(ret: np.ndarray | float | None, objectives: tuple[str, ...] | list[str] = ()) -> list[tuple]:
    """The return so far as (name, value) pairs: the scenario's objectives, ``return`` for a scalar."""
    if ret is None:
        return []
    r = np.asarray(ret, dtype=np.float64).reshape(-1)
    if len(objectives) == r.size:
        names = list(objectives)
    else:
        names = ["return"] if r.size == 1 else [f"r{i + 1}" for i in range(r.size)]
    return list(zip(names, map(float, r), strict=True))


def corner_text(t: int, ret: np.ndarray | float | None, objectives: tuple[str, ...] | list[str] = ()) -> str:
    """A frame's corner: ``t=12`` and the return so far, one line per objective."""
    pairs = named_return(ret, objectives)
    width = max((len(n) for n, _ in pairs), default=0)
    return "\n".join([f"t={t}", *(f"{n:<{width}} {v:+.1f}" for n, v in pairs)])


def describe(clip: ClipRecorder) -> str:
    """``40 steps, 21 frames of 240 x 240, return (time -40.00, treasure +0.00)``."""
    h, w = clip.frames[0].shape[:2] if clip.frames else (0, 0)
    line = f"{clip.steps} steps, {len(clip.frames)} frames of {w} x {h}"
    pairs = named_return(clip.vector_return, clip.objectives)
    if len(pairs) == 1 and pairs[0][0] == "return":
        return line + f", return {pairs[0][1]:+.2f}"
    return line + (", return (" + ", ".join(f"{n} {v:+.2f}" for n, v in pairs) + ")" if pairs else "")


class ClipRecorder(gym.Wrapper):
    """Draws a frame of the episode played through it every ``every`` steps (see the module's docstring).

    ``robot`` is the gim env to draw (default ``env.unwrapped``; a skill env
    passes its arena).  ``frames`` holds the last episode's frames, all of
    one size; ``steps`` and ``vector_return`` what it played.
    """

    def __init__(
        self,
        env: gym.Env,
        every: int = DEFAULT_EVERY,
        robot: Any = None,
        title: str | None = None,
        inches: float = FRAME_INCHES,
        dpi: int = FRAME_DPI,
    ) -> None:
        super().__init__(env)
        self.every = check_every(every)
        self.robot = robot if robot is not None else env.unwrapped
        self.title = title
        self.inches, self.dpi = float(inches), int(dpi)
        self.objectives = tuple(getattr(getattr(self.robot, "scenario", None), "objectives", ()) or ())
        self.caption: str | None = None
        self.frames: list[np.ndarray] = []
        self.trail: list[tuple[float, float]] = []
        self.steps = 0
        self.vector_return: np.ndarray | None = None
        self._first_pending = False

    def _xy(self) -> tuple[float, float]:
        x, y, _ = self.robot.pose
        return float(x), float(y)

    def _draw(self) -> None:
        from gim.envs.render import top_down_rgb

        frame = top_down_rgb(
            self.robot,
            inches=self.inches,
            dpi=self.dpi,
            trail=self.trail,
            corner=corner_text(self.steps, self.vector_return, self.objectives),
            caption=self.caption,
            title=self.title,
        )
        if self.frames and frame.shape != self.frames[0].shape:  # matplotlib keeps the canvas; a guard all the same
            raise RuntimeError(f"frame {len(self.frames)} is {frame.shape}, the first was {self.frames[0].shape}")
        self.frames.append(frame)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.frames, self.trail, self.steps, self.vector_return = [], [self._xy()], 0, None
        self._first_pending = True  # drawn at the first step, once the caller has set the first caption
        return obs, info

    def step(self, action):
        if self._first_pending:
            self._draw()
            self._first_pending = False
        obs, r, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        v = np.asarray(r, dtype=np.float64)
        self.vector_return = v.copy() if self.vector_return is None else self.vector_return + v
        self.trail.append(self._xy())
        if self.steps % self.every == 0 or terminated or truncated:
            self._draw()
        return obs, r, terminated, truncated, info

    def finish(self) -> list[np.ndarray]:
        """The frames, with the last state drawn when the episode was cut short off the stride."""
        if self._first_pending:
            self._draw()
            self._first_pending = False
        elif self.steps % self.every and len(self.frames) < frames_expected(self.steps, self.every):
            self._draw()
        return self.frames


def write_clip(frames: list[np.ndarray], path: str | Path, fps: float = DEFAULT_FPS) -> Path:
    """Encode ``frames`` (equal (H, W, 3) uint8 arrays) as ``path`` (.mp4: H.264 with imageio-ffmpeg;
    .gif: Pillow, looping), through a temporary file beside it that is renamed at the end."""
    import imageio.v3 as iio

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise UserError(f"{path}: a clip is .mp4 or .gif (got '{path.suffix}')")
    if not frames:
        raise RuntimeError("no frames to write")
    stack = np.stack(frames)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial{suffix}")
    try:
        if suffix == ".mp4":
            # 16-pixel blocks: the frames are 240 x 240, so ffmpeg gets them unchanged (no resize)
            iio.imwrite(tmp, stack, plugin="FFMPEG", fps=float(fps), codec="libx264", macro_block_size=16)
        else:
            iio.imwrite(tmp, stack, plugin="pillow", duration=int(round(1000.0 / float(fps))), loop=0)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


__all__ = [
    "ClipRecorder",
    "check_video_path",
    "corner_text",
    "describe",
    "episode_actions",
    "frames_expected",
    "record_episode",
    "write_clip",
]


def record_episode(top: gym.Env, clip: ClipRecorder, act, *, max_steps: int | None = None, caption=None, **reset):
    """One episode on ``top`` (``clip`` or a wrapper above it) with ``act(obs)``; returns the frames.

    ``caption(action)``, when given, names each decision on the frames drawn
    from it on; ``max_steps`` ends the clip early (counted in ``clip``'s steps).
    """
    obs, _ = top.reset(**reset)
    done = False
    while not done and (max_steps is None or clip.steps < max_steps):
        a = act(obs)
        if caption is not None:
            clip.caption = caption(a)
        obs, _, terminated, truncated, _ = top.step(a)
        done = terminated or truncated
    return clip.finish()


def episode_actions(spec: str | None, shape: tuple[int, ...], seed: int):
    """``(act, steps)`` for ``gim envs show --video``: ``act(obs)`` is uniform random (``spec`` None, seeded),
    one constant action (``"a,b,c,d"``) or one row per step of a ``.csv``/``.npy`` file; ``steps`` is the
    number of rows (the clip ends with them), None for the others (UserError for a bad spec)."""
    n = int(np.prod(shape))
    if spec is None:
        rng = np.random.default_rng(seed)
        return lambda obs: rng.uniform(-1.0, 1.0, shape).astype(np.float32), None
    path = Path(spec)
    if path.suffix.lower() in (".csv", ".npy"):
        if not path.is_file():
            raise UserError(f"--actions {spec}: no such file")
        try:
            rows = np.load(path) if path.suffix.lower() == ".npy" else np.loadtxt(path, delimiter=",", ndmin=2)
        except (OSError, ValueError) as exc:
            raise UserError(f"--actions {spec}: unreadable ({exc})") from exc
        rows = np.asarray(rows, dtype=np.float32).reshape(len(rows), -1) if np.ndim(rows) else np.empty((0, n))
    else:
        try:
            rows = np.array([[float(v) for v in spec.split(",")]], dtype=np.float32)
        except ValueError as exc:
            raise UserError(f"--actions '{spec}': give {n} numbers like 1,1,1,1 or a .csv/.npy file") from exc
    if rows.shape[0] == 0:
        raise UserError(f"--actions {spec}: no actions in it")
    if rows.shape[1] != n:
        raise UserError(f"--actions {spec}: each action has {n} numbers (got {rows.shape[1]} per row)")
    if not np.isfinite(rows).all() or (np.abs(rows) > 1.0).any():
        raise UserError(f"--actions {spec}: the wheel controls are in [-1, 1]")
    if rows.shape[0] == 1:
        return lambda obs: rows[0].reshape(shape).copy(), None
    it = iter(rows)
    return lambda obs: next(it).reshape(shape).copy(), int(rows.shape[0])
