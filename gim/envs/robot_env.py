"""The robot env: arena + robot + sensors + camera + one scenario, as a Gymnasium env.

Every scenario's observation is ``Box(0, 1, (16 + camera_dim,))`` (proximity
readings, then the camera part), the action is ``Box(-1, 1, (4,))`` (the four
wheel controls) and the reward is a float32 vector with ``reward_space``
(MO-Gymnasium convention), so a skill learned in the static arena runs
unchanged in every scenario.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from omegaconf import OmegaConf

from gim.envs.arena import WALL_THICKNESS, arena_boxes, sample_free_positions
from gim.envs.camera import Camera, CameraFrame
from gim.envs.nonstationary import layout_after_moves, moves_before
from gim.envs.robot import Robot
from gim.envs.scenarios.base import Scenario, SceneObject
from gim.envs.sensors import N_SENSORS, ProximitySensors
from gim.envs.sim import CLASS_RGBA, Box, Simulation
from gim.schema import EnvConfig, ScenarioConfig

LAYOUT_STREAM = 0x6C61796F  # separates the layout's random stream from others
HIDDEN_Z = -10.0  # where absent objects wait, out of every ray's way
PLACE_MARGIN = 0.45  # free space around a placed object's centre
PLACE_SEPARATION = 0.8  # distance between objects' centres


def layout_hash(positions: np.ndarray) -> str:
    """A short fingerprint of the objects' positions (to 1 mm): equal layouts, equal hashes."""
    import hashlib

    grid = np.round(np.asarray(positions, dtype=np.float64) * 1000.0).astype(np.int64)
    return hashlib.sha1(grid.tobytes()).hexdigest()[:10]


def as_config(cls: type, value: Any) -> Any:
    """A schema dataclass from an instance, a dict of overrides or None (validated)."""
    if isinstance(value, cls):
        return value
    base = OmegaConf.structured(cls)
    if value is not None:
        if dataclasses.is_dataclass(value):
            value = OmegaConf.structured(value)
        base = OmegaConf.merge(base, value)
    return OmegaConf.to_object(base)


class RobotEnv(gym.Env):
    """The gim env: the arena, the robot, its sensors and camera, composed with one scenario.

    ``scenario`` is a registered name (``"ts"``; ``gim.envs.scenarios.registry``) or a
    :class:`~gim.envs.scenarios.base.Scenario` subclass; the Gymnasium ids pass the name
    (``gym.make("gim/TreasureSearch-v0")`` is ``RobotEnv(scenario="ts")``).  The scenario
    class's docstring documents the env (``env.unwrapped.__doc__``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: str | type[Scenario] = "arena",
        layout_seed: int = 0,
        non_stationary: bool = False,
        env_config: EnvConfig | dict | None = None,
        scenario_config: ScenarioConfig | dict | None = None,
        camera_backend: str | None = None,
        obs_format: str | None = None,
        render_mode: str | None = None,
        **scenario_params: Any,
    ) -> None:
        cfg = as_config(EnvConfig, env_config)
        if camera_backend is not None:
            cfg.camera.backend = camera_backend
        if obs_format is not None:
            cfg.camera.format = obs_format
        if isinstance(scenario, str):
            from gim.envs.scenarios.registry import scenario_class

            scenario = scenario_class(scenario)
        self.scenario_cls = scenario
        self.__doc__ = scenario.__doc__
        scfg = as_config(scenario.config_cls, scenario_config)
        if scenario_params:
            scfg = as_config(scenario.config_cls, {**dataclasses.asdict(scfg), **scenario_params})
        self.cfg, self.scenario_cfg = cfg, scfg
        self.layout_seed = int(layout_seed)
        self.non_stationary = bool(non_stationary)
        self.render_mode = render_mode

        self.boxes: list[Box] = arena_boxes(cfg.arena.size, cfg.arena.object_height)
        self.scenario = self.scenario_cls(scfg)
        rng = np.random.default_rng([self.layout_seed, LAYOUT_STREAM])
        self.objects: list[SceneObject] = self.scenario.layout(rng, self._place)
        self.initial_positions = np.array([o.xy for o in self.objects]).reshape(-1, 2)
        self.movable = [i for i, o in enumerate(self.objects) if o.movable]
        self.layout_moves = 0
        self._build_world()

        n_obs = N_SENSORS + self.camera.dim
        self.observation_space = gym.spaces.Box(0.0, 1.0, (n_obs,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), dtype=np.float32)
        n = self.scenario.n_objectives
        self.reward_dim = n  # MO-Gymnasium's convention (its wrappers and MORL-Baselines read it)
        self.reward_space = gym.spaces.Box(
            np.array(self.scenario.reward_low, dtype=np.float32).reshape(n),
            np.array(self.scenario.reward_high, dtype=np.float32).reshape(n),
            (n,),
            dtype=np.float32,
        )
        self.episode_index = 0  # index of the episode the next reset starts
        # the layout clock: None counts this env's resets (standalone use); a protocol sets the index of its
        # own episode here before each reset, so bookkeeping rollouts and extra resets never move the layout
        self.layout_episode: int | None = None
        self.layout_hash = layout_hash(self.positions())
        self.t = 0
        self.pose = (0.0, 0.0, 0.0)
        self.last_sensors = np.ones(N_SENSORS)
        self.last_frame: CameraFrame | None = None

    def _build_world(self) -> None:
        """Create the physics client with the arena, the objects at their positions and the robot."""
        cfg = self.cfg
        self.sim = Simulation(cfg.sim.control_period / cfg.sim.substeps, cfg.sim.substeps)
        for b in self.boxes:
            self.sim.add_box(b, CLASS_RGBA[b.object_class], solid=True)
        half = cfg.arena.object_half_size
        for obj in self.objects:
            box = Box((float(obj.xy[0]), float(obj.xy[1])), (half, half), cfg.arena.object_height, obj.kind)
            obj.body = self.sim.add_box(box, CLASS_RGBA[obj.kind], solid=False)
            obj.present = True
        self.robot = Robot(self.sim, cfg.robot.f_max, cfg.robot.wheel_speed_max)
        self.sensors = ProximitySensors(self.sim, cfg.sensors.range, cfg.sensors.height)
        cam = cfg.camera
        self.camera = Camera(
            self.sim,
            getattr(cam.backend, "value", cam.backend),
            getattr(cam.format, "value", cam.format),
            cam.size,
            cam.fov_deg,
            cam.height,
            cam.max_depth,
            cfg.arena.object_height,
            bound=cfg.arena.size / 2.0 + WALL_THICKNESS,
        )

    def rebuild(self) -> None:
        """A fresh physics client in the current layout.

        Bullet's broad phase keeps a history of every body added and removed,
        and that history nudges the numbers.  Long runs call this at each
        checkpoint, so that a resumed run continues exactly as an uninterrupted one.
        """
        self.sim.close()
        self._build_world()

    # -- layout -------------------------------------------------------------
    def _place(self, rng: np.random.Generator, n: int, taken: list[np.ndarray]) -> list[np.ndarray]:
        return sample_free_positions(
            rng,
            n,
            self.cfg.arena.size,
            self.boxes,
            list(taken) + self.scenario.keep_clear(),
            PLACE_MARGIN,
            PLACE_SEPARATION,
        )

    def positions(self) -> np.ndarray:
        """Current layout positions of the scenario objects, shape (n, 2)."""
        return np.array([o.xy for o in self.objects]).reshape(-1, 2)

    def _apply_layout(self, moves: int) -> None:
        ns = self.cfg.nonstationary
        pos = layout_after_moves(
            self.initial_positions, self.movable, self.layout_seed, moves, ns.fraction, self._place
        )
        for obj, p in zip(self.objects, pos, strict=True):
            obj.xy = np.array(p)
        self.layout_moves = moves

    def set_present(self, obj: SceneObject, present: bool) -> None:
        """Show or hide an object (a dead victim, a carried resource)."""
        if obj.present == present:
            return
        obj.present = present
        z = self.cfg.arena.object_height / 2.0 if present else HIDDEN_Z
        self.sim.move_body(obj.body, (float(obj.xy[0]), float(obj.xy[1])), z)

    # -- gymnasium API --------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        # a fresh robot body: no contact cache survives from the last episode,
        # so the same seed gives the same episode whatever came before
        self.robot.reload()
        if "episode" in options:
            self.episode_index = int(options["episode"])
        if self.non_stationary:
            clock = self.episode_index if self.layout_episode is None else self.layout_episode
            moves = moves_before(clock, self.cfg.nonstationary.every_episodes)
            if moves != self.layout_moves:
                self._apply_layout(moves)
                self.layout_hash = layout_hash(self.positions())
        z = self.cfg.arena.object_height / 2.0
        for obj in self.objects:
            obj.present = True
            self.sim.move_body(obj.body, (float(obj.xy[0]), float(obj.xy[1])), z)
        pose = options.get("pose") or self.scenario.start_pose(self.np_random, self)
        self.robot.reset_pose(*map(float, pose))
        self.pose = self.robot.pose()
        self.scenario.reset(self, self.np_random)
        self.t = 0
        self.episode_index += 1
        obs = self._observe()
        return obs, self._info({})

    def step(self, action):
        self.robot.apply(action)
        self.sim.step()
        self.t += 1
        self.pose = self.robot.pose()
        reward, terminated, sinfo = self.scenario.step(self, self.np_random)
        obs = self._observe()
        truncated = (not terminated) and self.t >= self.cfg.sim.episode_steps
        return obs, np.asarray(reward, dtype=np.float32), bool(terminated), bool(truncated), self._info(sinfo)

    def _observe(self) -> np.ndarray:
        self.pose = self.robot.pose()
        self.last_sensors = self.sensors.read(self.pose)
        self.last_frame = self.camera.frame(self.pose)
        cam = self.camera.observation(self.last_frame)
        return np.concatenate([self.last_sensors, cam]).astype(np.float32)

    def _info(self, extra: dict) -> dict:
        c = self.robot.controls
        info = {
            "pose": self.pose,
            "rpm": self.robot.rpm(),
            "forces": (c.force_left, c.force_right),
            "directions": (c.dir_left, c.dir_right),
        }
        info.update(extra)
        return info

    def teleport_robot(self, pose: tuple[float, float, float]) -> None:
        """Put the robot at a pose at once (e.g. sent home after an attack)."""
        self.robot.reset_pose(*pose)
        self.pose = self.robot.pose()

    def camera_image(self) -> np.ndarray:
        """The current (64, 64) camera picture."""
        if self.last_frame is None:
            self.last_frame = self.camera.frame(self.robot.pose())
        return self.camera.image(self.last_frame)

    def render(self):
        if self.render_mode == "rgb_array":
            from gim.envs.render import top_down_rgb

            return top_down_rgb(self)
        return None

    def close(self) -> None:
        self.sim.close()
        super().close()
