"""Phase 1's learning cycle: a sampler picks a skill, its DDPG practises, every skill is measured.

Per cycle (paper, "Methodology"; DESIGN.md 5):

1. the sampler (GIME or random) picks skill k;
2. skill k's Stable-Baselines3 DDPG (OU noise) trains for ``episodes_per_cycle``
   episodes in the static arena on skill k's reward, continuing its own training;
3. every skill's success ratio is measured on ``eval_episodes`` episodes;
4. the sampler learns from the measurement (GIME: predictor and Q-learner).

After every cycle the run folder holds a checkpoint (only the practised
skill's model and replay buffer change), so a killed run started again with
the same command continues from its last finished cycle and ends with the
same library and metrics as an uninterrupted one: every cycle re-seeds the
global random streams and the env from (seed, cycle).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from gim import runs
from gim.checkpoint import load_model, load_state, model_files, save_model, save_state
from gim.ddpg import SkillDDPG, configure_torch, make_ddpg, pre_tanh_abs_mean
from gim.errors import UserError
from gim.metrics import exploration_ratio, success_ratio_last_cycles
from gim.runs import stream_seed
from gim.skills.env import SkillEnv
from gim.skills.library import SkillLibrary
from gim.skills.rewards import SKILL_NAMES, SKILL_REWARDS_VERSION, SKILLS, episode_succeeds
from gim.skills.samplers import make_sampler

CHECKPOINT_FORMAT = 2  # 2: safetensors + JSON + npz (1 was SB3's pickled zips and buffers)


def config_hash(cfg: DictConfig) -> str:
    """Hash of the parts of the config that decide a skills run's results, and the skill rewards' version (a run
    begun under other rewards is not resumed)."""
    keys = ("seed", "sampler", "env", "skill_learning")
    return runs.config_hash(cfg, keys, drop=("env.nonstationary",), skill_rewards=str(SKILL_REWARDS_VERSION))


def run_dir_for(cfg: DictConfig) -> Path:
    return Path(cfg.runs_dir) / "skills" / cfg.sampler.name / f"seed{int(cfg.seed)}"


def validate(cfg: DictConfig) -> None:
    """Bad values a schema cannot see (UserError, one line)."""
    s = cfg.skill_learning
    for key in ("cycles", "episodes_per_cycle", "eval_episodes", "last_cycles"):
        if int(s[key]) < 1:
            raise UserError(f"skill_learning.{key} must be at least 1 (got {s[key]})")
    if float(s.ddpg.pre_tanh_penalty) > 0 and not bool(cfg.compute.lean_update):
        raise UserError(
            f"skill_learning.ddpg.pre_tanh_penalty={float(s.ddpg.pre_tanh_penalty):g} needs the lean update "
            "(SB3's own train() has DDPG's loss only): set compute.lean_update=true or the penalty to 0"
        )


def practise(model, env: SkillEnv, seed: int, cycle: int, steps: int) -> None:
    """One skill's DDPG trains ``steps`` control steps in cycle ``cycle`` of run ``seed``, seeded by the cycle."""
    env.arena.rebuild()  # same physics history from every checkpoint on
    model.set_random_seed(stream_seed(seed, cycle, 1))  # global streams and the action space's
    model.env.seed(stream_seed(seed, cycle, 2))
    model._last_obs = None  # every cycle starts a fresh episode (resume-exact)
    model.action_noise.reset()
    model.learn(total_timesteps=steps, reset_num_timesteps=False, progress_bar=False)


VISITED = 5000  # the most recent stored states :func:`visited_pre_tanh` reads


def visited_pre_tanh(model, last: int = VISITED) -> float | None:
    """The skill actor's mean |pre-tanh output| over the last ``last`` states of its replay buffer (the states it
    practised in), or None when it holds none: near 0 the actor's gradient flows, above about 3 its tanh is
    saturated and DDPG's loss no longer moves it (``ddpg.pre_tanh_penalty``)."""
    buf = model.replay_buffer
    size = buf.size()
    if size == 0:
        return None
    idx = (buf.pos - 1 - np.arange(min(int(last), size))) % buf.buffer_size
    return pre_tanh_abs_mean(model, buf.observations[idx, 0])


class SkillTrainer:
    """One phase-1 run: ten DDPGs, one sampler, the learning cycle and its checkpoints."""

    def __init__(self, cfg: DictConfig, world=None) -> None:
        """``world``: a function returning a new RobotEnv to learn in (default: the static arena)."""
        validate(cfg)
        self.device = configure_torch(cfg.compute)
        self.cfg = cfg
        self.seed = int(cfg.seed)
        self.run_dir = run_dir_for(cfg)
        self.ckpt = self.run_dir / "checkpoint"
        env_cfg = OmegaConf.to_object(cfg.env)
        tau = float(cfg.skill_learning.tau)
        ddpg = cfg.skill_learning.ddpg
        make = world or (lambda: None)
        self.envs = [SkillEnv(s, env_cfg, tau, make()) for s in SKILLS]
        self.eval_env = SkillEnv(SKILLS[0], env_cfg, tau, make())
        self.episode_steps = int(cfg.env.sim.episode_steps)
        self.models = [
            make_ddpg(SkillDDPG, env, ddpg, stream_seed(self.seed, k, 11), self.device, bool(cfg.compute.lean_update))
            for k, env in enumerate(self.envs)
        ]
        sampler_params = OmegaConf.to_container(cfg.sampler)
        name = sampler_params.pop("name")
        self.sampler = make_sampler(name, len(SKILLS), stream_seed(self.seed, 12), **sampler_params)
        self.rows: list[dict] = []
        self.files: dict[int, str] = {}
        self.mlflow_run_id: str | None = None
        self.next_cycle = 0

    # -- checkpoints ----------------------------------------------------
    def restore(self) -> bool:
        """Load the last checkpoint if there is one; True when something was restored."""
        state = runs.read_state(self.ckpt)
        if not state:
            return False
        runs.check_same_config(state, config_hash(self.cfg), self.run_dir)
        if state.get("format") != CHECKPOINT_FORMAT:
            raise UserError(
                f"{self.ckpt} was written by an older gim (pickled SB3 files, which are never loaded now); "
                f"delete {self.run_dir} to start over"
            )
        for k_str, stem in state["files"].items():
            k = int(k_str)
            load_model(self.models[k], self.ckpt / stem)  # safetensors, JSON and npz: nothing is unpickled
            self.files[k] = stem
        self.sampler.load_state_dict(load_state(self.ckpt / state["sampler"]))
        self.rows = state["rows"]
        self.mlflow_run_id = state.get("mlflow_run_id")
        self.next_cycle = int(state["cycle_done"]) + 1
        return True

    def _checkpoint(self, cycle: int, skill: int) -> None:
        self.ckpt.mkdir(parents=True, exist_ok=True)
        stem = f"skill{skill}.c{cycle}"
        save_model(self.models[skill], self.ckpt / stem)
        self.files[skill] = stem
        sampler_file = f"sampler.c{cycle}"
        save_state(self.ckpt / sampler_file, self.sampler.state_dict())
        state = {
            "format": CHECKPOINT_FORMAT,
            "cycle_done": cycle,
            "files": {str(k): v for k, v in self.files.items()},
            "sampler": sampler_file,
            "rows": self.rows,
            "mlflow_run_id": self.mlflow_run_id,
            "config_hash": config_hash(self.cfg),
        }
        runs.write_state(self.ckpt, state)
        keep = set().union(*(model_files(v) for v in self.files.values()))
        keep |= {f"{sampler_file}.json", f"{sampler_file}.safetensors", runs.STATE}
        for f in self.ckpt.iterdir():
            if f.name not in keep:
                f.unlink()

    # -- the cycle ------------------------------------------------------
    def practise(self, cycle: int, skill: int) -> None:
        """Step 2: skill's DDPG trains for ``episodes_per_cycle`` episodes."""
        steps = int(self.cfg.skill_learning.episodes_per_cycle) * self.episode_steps
        practise(self.models[skill], self.envs[skill], self.seed, cycle, steps)

    def evaluate(self, cycle: int) -> np.ndarray:
        """Step 3: every skill's success ratio over ``eval_episodes`` deterministic episodes."""
        n = int(self.cfg.skill_learning.eval_episodes)
        ratios = np.zeros(len(SKILLS))
        env = self.eval_env
        env.arena.rebuild()
        for j, skill in enumerate(SKILLS):
            env.skill = skill
            actor = self.models[j].actor
            wins = 0
            for e in range(n):
                obs, _ = env.reset(seed=stream_seed(self.seed, cycle, 3, j, e))
                rewards: list[float] = []
                done = False
                while not done:
                    with torch.no_grad():
                        act = actor(torch.as_tensor(obs, device=self.device).unsqueeze(0)).cpu().numpy()[0]
                    obs, r, term, trunc, _ = env.step(act)
                    rewards.append(r)
                    done = term or trunc
                wins += episode_succeeds(skill, rewards)
            ratios[j] = wins / n
        return ratios

    def cycle(self, cycle: int) -> tuple[int, np.ndarray, dict]:
        """One learning cycle: the sampler chooses a skill, it is practised, every skill is evaluated, the
        sampler learns from the success; the cycle's row (kept in ``rows``) is returned with the skill and the
        success ratios."""
        skill = self.sampler.choose()
        self.practise(cycle, skill)
        success = self.evaluate(cycle)
        info = self.sampler.update(skill, success)
        row = {"cycle": cycle, "skill": skill, **info}
        row.update({f"success/{n}": float(s) for n, s in zip(SKILL_NAMES, success, strict=True)})
        self.rows.append(row)
        return skill, success, row

    def run(self, progress: bool = True) -> dict:
        """All remaining cycles, then the library; returns the run's summary metrics."""
        import mlflow
        from tqdm.auto import tqdm

        from gim.errors import check_interrupted
        from gim.tracking import mlflow_run, resumable_at

        cycles = int(self.cfg.skill_learning.cycles)
        name = f"skills-{self.cfg.sampler.name}-seed{self.seed}"
        done = lambda: int(runs.read_state(self.ckpt).get("cycle_done", -1)) + 1  # noqa: E731
        with (
            resumable_at(self.run_dir, done, "cycle"),
            mlflow_run(self.cfg, name, self.mlflow_run_id, tags={"phase": "skills"}) as run,
        ):
            self.mlflow_run_id = run.info.run_id
            with tqdm(
                total=cycles,
                initial=self.next_cycle,
                desc=name,
                unit="cycle",
                disable=not progress,
                file=sys.stderr,
            ) as bar:
                for cycle in range(self.next_cycle, cycles):
                    check_interrupted()  # a signal swallowed in a finalizer during the last cycle
                    skill, success, row = self.cycle(cycle)
                    mlflow.log_metrics({k: float(v) for k, v in row.items() if k != "cycle"}, step=cycle)
                    self._checkpoint(cycle, skill)
                    bar.set_postfix_str(f"{SKILL_NAMES[skill]} mean success {success.mean():.2f}")
                    bar.update(1)
            check_interrupted()  # a signal swallowed during the last cycle
            summary = self.summary()
            mlflow.log_metrics({f"final/{k}/{n}": v for k in ("success", "exploration") for n, v in summary[k].items()})
            mlflow.log_metrics({f"final/pre_tanh/{n}": v for n, v in summary["pre_tanh"].items() if v is not None})
            lib = self.save_library(summary)
            check = self.check(lib)
            check_interrupted()  # the behaviour check resets envs: a signal swallowed there
            summary["check"] = {n: r["passed"] for n, r in check.items()}
            mlflow.log_metrics({f"check/{n}": float(r["passed"]) for n, r in check.items()})
            self._write_tables(summary)
            mlflow.log_artifacts(str(lib), artifact_path="skill_library")
            mlflow.log_artifact(str(self.run_dir / "cycles.csv"))
            mlflow.log_artifact(str(self.run_dir / "metrics.json"))
        return summary

    def summary(self) -> dict:
        """Success ratio over the last cycles, exploration ratio and the actor's mean |pre-tanh| on the states it
        practised in (:func:`visited_pre_tanh`; None for a skill never practised), per skill."""
        success = np.array([[r[f"success/{n}"] for n in SKILL_NAMES] for r in self.rows])
        sampled = [r["skill"] for r in self.rows]
        last = success_ratio_last_cycles(success, int(self.cfg.skill_learning.last_cycles))
        expl = exploration_ratio(sampled, len(SKILLS))
        return {
            "success": dict(zip(SKILL_NAMES, map(float, last), strict=True)),
            "exploration": dict(zip(SKILL_NAMES, map(float, expl), strict=True)),
            "pre_tanh": {n: visited_pre_tanh(m) for n, m in zip(SKILL_NAMES, self.models, strict=True)},
        }

    def save_library(self, summary: dict) -> Path:
        actors = {s.name: m.actor.mu for s, m in zip(SKILLS, self.models, strict=True)}
        env = self.envs[0]
        return SkillLibrary.save(
            self.run_dir / "library",
            actors,
            env.observation_space,
            env.action_space,
            list(self.cfg.skill_learning.ddpg.net_arch),
            OmegaConf.to_container(self.cfg, resolve=True),
            summary,
        )

    def check(self, lib: Path) -> dict:
        """The finished library's behaviour check (:mod:`gim.skills.check`), kept as ``library/check.json``."""
        from gim.skills.check import check_library

        sl = self.cfg.skill_learning
        check = check_library(SkillLibrary.load(lib), OmegaConf.to_object(self.cfg.env), float(sl.tau))
        runs.write_json_atomic(lib / "check.json", check)
        return check

    def _write_tables(self, summary: dict) -> None:
        import pandas as pd

        pd.DataFrame(self.rows).to_csv(self.run_dir / "cycles.csv", index=False)
        (self.run_dir / "metrics.json").write_text(json.dumps(summary, indent=2))

    def close(self) -> None:
        for env in [*self.envs, self.eval_env]:
            env.close()


def train_skills(cfg: DictConfig, progress: bool = True) -> dict:
    """``gim skills train``: one run (resumed when its folder holds a checkpoint)."""
    validate(cfg)
    runs.check_writable(cfg.runs_dir)
    with runs.one_writer(run_dir_for(cfg)):
        return _train_skills(cfg, progress)


def _train_skills(cfg: DictConfig, progress: bool) -> dict:
    out = run_dir_for(cfg)
    if (out / "library" / "manifest.json").is_file() and (out / "metrics.json").is_file():
        if runs.read_state(out / "checkpoint").get("config_hash") == config_hash(cfg):
            print(f"{out}: already finished; library at {out / 'library'}", file=sys.stderr)
            return json.loads((out / "metrics.json").read_text())
    trainer = SkillTrainer(cfg)
    try:
        if trainer.restore():
            print(f"resuming {out} after cycle {trainer.next_cycle}", file=sys.stderr)  # cycles done, as Ctrl-C says
        return trainer.run(progress=progress)
    finally:
        trainer.close()
