"""``gim lifelong run``: phase 2 switches itself on (the paper's future work; the project's extension).

One robot lives in one world, the layout of ``seed`` in ``scenario``:

1. it starts with the scenario's objects absent (the static arena) and learns
   the generic skills with GIME, phase 1's learning cycle, roaming from the
   static arena's random start poses;
2. at the robot's episode ``lifelong.appear_episode`` (practice and
   evaluation episodes alike, checked between cycles) the objects appear;
3. a drift detector (``lifelong.drift``, river's, on the per-episode
   observation summaries of :mod:`gim.morl.drift`) watches everything the
   robot sees; at its first alarm phase 1 stops, the skill library learned
   so far is saved, and phase 2 (``lifelong.method`` on the scenario's
   protocol) starts with it;
4. ``lifelong.json`` records when the objects appeared, when the alarm came
   (the delay, in episodes) and phase 2's summary.

The first alarm starts phase 2 whenever it comes; one before the objects
appeared is recorded as premature (a false alarm).  By default the detector
is Page-Hinkley on the share of steps with a scenario object in view (0 in
the static arena).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from gim.errors import UserError, check_interrupted


def appearing(inner: type):
    """The scenario ``inner`` with its objects absent until ``shown``, the robot starting anywhere free."""
    from gim.envs.scenarios.static_arena import StaticArena

    class Appearing(inner):
        shown = False

        def start_pose(self, rng, env):
            return StaticArena.start_pose(self, rng, env)

        def reset(self, env, rng):
            super().reset(env, rng)
            if not self.shown:
                for o in env.objects:
                    env.set_present(o, False)

        def step(self, env, rng):
            if not self.shown:
                return np.zeros(self.n_objectives, dtype=np.float32), False, {}
            return super().step(env, rng)

    Appearing.__name__ = Appearing.__qualname__ = f"Appearing{inner.__name__}"
    return Appearing


def living_world(cfg: DictConfig, log: list):
    """A factory of RobotEnvs of the one world; each appends its finished episodes' observation summaries to
    ``log`` (in the order the robot lives them)."""
    from gim.envs.robot_env import RobotEnv
    from gim.envs.scenarios import scenario_class
    from gim.morl.drift import EpisodeSummary

    scenario = appearing(scenario_class(cfg.scenario.name))

    class LivingWorld(RobotEnv):
        def reset(self, **kwargs):
            self.summary = EpisodeSummary()
            return super().reset(**kwargs)

        def step(self, action):
            out = super().step(action)
            self.summary.add(self.last_sensors, self.last_frame.cls)
            if out[2] or out[3]:
                log.append(self.summary.features())
            return out

    def make():
        return LivingWorld(
            scenario,
            layout_seed=int(cfg.seed),
            env_config=OmegaConf.to_object(cfg.env),
            scenario_config=OmegaConf.to_object(cfg.scenario),
        )

    return make


def run_dir_for(cfg: DictConfig) -> Path:
    return Path(cfg.runs_dir) / "lifelong" / str(cfg.scenario.name) / f"seed{int(cfg.seed)}"


def lifelong_run(cfg: DictConfig, overrides: list[str] = (), progress: bool = True) -> dict:
    """Phase 1 until the alarm after the objects appear, then phase 2 with the library so far (``overrides``: the
    command line's, which phase 2's config is composed from too)."""
    from tqdm.auto import tqdm

    from gim.envs.scenarios import scenario_class, scenarios
    from gim.morl.drift import DriftMonitor
    from gim.runs import check_same_config, check_writable, config_hash
    from gim.skills.trainer import SkillTrainer

    life = cfg.lifelong
    if not scenario_class(cfg.scenario.name).compared:
        raise UserError(f"gim lifelong run needs a scenario with objects (scenario={'|'.join(scenarios())})")
    if int(life.appear_episode) < 0 or int(life.max_episodes) <= int(life.appear_episode):
        raise UserError(
            f"lifelong.max_episodes ({life.max_episodes}) must exceed "
            f"lifelong.appear_episode ({life.appear_episode}) >= 0"
        )
    if getattr(life.drift.detector, "value", life.drift.detector) == "none":
        raise UserError("lifelong.drift.detector=none would never start phase 2; use adwin or page_hinkley")
    check_writable(cfg.runs_dir)
    out = run_dir_for(cfg)
    keys = ("seed", "scenario", "sampler", "skill_learning", "env", "lifelong", "protocol", "compute")
    digest = config_hash(cfg, keys)
    if (out / "lifelong.json").is_file():
        done = json.loads((out / "lifelong.json").read_text())
        check_same_config(done, digest, out)
        return done
    skills_cfg = OmegaConf.merge(cfg, {"runs_dir": str(out / "phase1")})
    seen: list[dict] = []
    trainer = SkillTrainer(skills_cfg, world=living_world(cfg, seen))
    worlds = [e.arena for e in [*trainer.envs, trainer.eval_env]]
    monitor = DriftMonitor(life.drift, ("all",))
    appeared, alarm, episode, cycle = None, None, 0, 0
    bar = tqdm(
        total=int(life.max_episodes),
        desc=f"lifelong-{cfg.scenario.name}-seed{cfg.seed}",
        unit="episode",
        disable=not progress,
        file=sys.stderr,
    )
    while alarm is None and episode < int(life.max_episodes):
        check_interrupted()  # a signal swallowed in a finaliser during the last cycle
        if appeared is None and episode >= int(life.appear_episode):
            appeared = episode
            for w in worlds:
                w.scenario.shown = True
        trainer.cycle(cycle)
        for feats in seen:
            for a in monitor.observe_observations(feats, episode):
                if alarm is None:  # the first alarm starts phase 2, whenever it comes
                    alarm = a
            episode += 1
        bar.update(len(seen))
        seen.clear()
        cycle += 1
    bar.close()
    record = {
        "scenario": cfg.scenario.name,
        "seed": int(cfg.seed),
        "appear_episode": appeared,
        "alarm_episode": None if alarm is None else alarm.episode,
        # negative: a false alarm before the objects appeared started phase 2 too early
        "delay": None if alarm is None or appeared is None else alarm.episode - appeared,
        "premature": alarm is not None and (appeared is None or alarm.episode < appeared),
        "alarm_stream": None if alarm is None else alarm.stream,
        "phase1_cycles": cycle,
        "phase1_episodes": episode,
        "phase2": None,
        "config_hash": digest,
    }
    out.mkdir(parents=True, exist_ok=True)
    if alarm is not None:
        summary = trainer.summary()
        library = trainer.save_library(summary)
        trainer.close()
        from gim.config import compose
        from gim.morl.protocol import run_protocol

        own_keys = ("method=", "skills=", "runs_dir=", "stationary=")
        p2 = compose(
            [
                *[o for o in overrides if not o.startswith(own_keys)],
                f"method={life.method}",
                f"skills={library}",
                f"runs_dir={out / 'phase2'}",
                "stationary=true",
            ]
        )
        s = run_protocol(p2, progress=progress)
        record["phase2"] = {k: s[k] for k in ("method", "sum_of_median_rewards", "median_scalarised")}
        record["library"] = str(library)
    else:
        trainer.close()
    (out / "lifelong.json").write_text(json.dumps(record, indent=2))
    return record
