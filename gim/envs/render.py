"""Pictures of an env for people: the top-down layout and the camera frame."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from gim.envs.robot_env import RobotEnv


def _figure(
    env: RobotEnv,
    *,
    inches: float = 6.0,
    dpi: int = 100,
    trail: Sequence[tuple[float, float]] | None = None,
    corner: str | None = None,
    caption: str | None = None,
    title: str | None = None,
):
    """The top-down figure; a video frame adds the robot's ``trail`` of past (x, y) points, a ``corner`` text
    (top left, e.g. the return so far), a ``caption`` (bottom, e.g. the skill being run) and its own ``title``.
    The canvas is exactly ``inches * dpi`` pixels square whatever is drawn (a video's frames keep one size)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle

    from gim.envs.robot import BODY_LENGTH, BODY_WIDTH
    from gim.envs.sim import CLASS_RGBA

    fig, ax = plt.subplots(figsize=(inches, inches), dpi=dpi)
    small = inches < 6.0
    if small:  # a video frame: less margin, smaller type
        fig.subplots_adjust(left=0.1, right=0.97, bottom=0.07, top=0.9)
        ax.tick_params(labelsize=5, length=2, pad=1)
    h = env.cfg.arena.size / 2.0
    ax.set_xlim(-h - 0.2, h + 0.2)
    ax.set_ylim(-h - 0.2, h + 0.2)
    ax.set_aspect("equal")
    ax.set_facecolor("#f4f1ea")
    for b in env.boxes:
        (cx, cy), (hx, hy) = b.center, b.half_extents
        ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color=CLASS_RGBA[b.object_class]))
    s = env.cfg.arena.object_half_size
    for o in env.objects:
        x, y = o.xy
        alpha = 1.0 if o.present else 0.25
        for z in env.scenario.zones(o):
            if z.shape == "circle":
                ax.add_patch(Circle((x, y), z.size, color=z.rgba))
            else:
                ax.add_patch(Rectangle((x - z.size, y - z.size), 2 * z.size, 2 * z.size, color=z.rgba))
        ax.add_patch(Rectangle((x - s, y - s), 2 * s, 2 * s, color=CLASS_RGBA[o.kind], alpha=alpha))
        label = f"{o.value:g}" if o.kind == "treasure" else o.kind
        ax.annotate(label, (x, y + s + 0.05), ha="center", fontsize=7)
    if trail is not None and len(trail) > 1:
        path = np.asarray(trail, dtype=float)
        ax.plot(path[:, 0], path[:, 1], color="#b22", lw=1.0, alpha=0.6, zorder=2.5)
    x, y, yaw = env.pose
    c, si = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -si], [si, c]])
    corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * [BODY_LENGTH / 2, BODY_WIDTH / 2]
    ax.add_patch(Polygon(corners @ rot.T + [x, y], color="#b22", zorder=3))
    from gim.envs.sensors import INSET

    start, end = env.sensors.rays(env.pose)
    unit = (end[:, :2] - start[:, :2]) / (env.sensors.range + INSET)
    start = start[:, :2] + INSET * unit
    hit = start + unit * env.sensors.range * env.last_sensors[:, None]
    for p0, p1 in zip(start, hit, strict=True):
        ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color="#28c", lw=0.8, zorder=2)
    ax.arrow(x, y, 0.35 * c, 0.35 * si, width=0.02, color="white", zorder=4)
    text = dict(fontsize=6.5 if small else 9, zorder=5, bbox=dict(facecolor="white", alpha=0.75, lw=0, pad=1.5))
    if corner:
        ax.text(0.02, 0.98, corner, transform=ax.transAxes, ha="left", va="top", family="monospace", **text)
    if caption:
        ax.text(0.5, 0.02, caption, transform=ax.transAxes, ha="center", va="bottom", **text)
    heading = (
        title if title is not None else f"{env.scenario.label or env.scenario.name}  layout_seed={env.layout_seed}"
    )
    ax.set_title(heading, **(dict(fontsize=6.5, pad=3) if small else {}))
    return fig


def top_down_rgb(env: RobotEnv, **frame) -> np.ndarray:
    """The layout seen from above as an (H, W, 3) uint8 array (``frame``: :func:`_figure`'s keyword arguments)."""
    import matplotlib.pyplot as plt

    fig = _figure(env, **frame)
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return rgb


def save_layout_png(env: RobotEnv, path: Path) -> None:
    """Write the top-down layout picture."""
    import matplotlib.pyplot as plt

    fig = _figure(env)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def save_camera_png(env: RobotEnv, path: Path, scale: int = 4) -> None:
    """Write the robot's camera frame, each pixel ``scale`` x ``scale``."""
    from PIL import Image

    img = (np.clip(env.camera_image(), 0, 1) * 255).astype(np.uint8)
    size = (img.shape[1] * scale, img.shape[0] * scale)
    Image.fromarray(img, mode="L").resize(size, Image.NEAREST).save(path)
