"""Watching what a finished phase-2 run learned: one test episode of the policy that serves a preference.

``gim morl show RUN_DIR preference=w1,w2 --video FILE``: the run folder's
``config.yaml`` rebuilds its env (scenario, group, layout seed); the member
of ``coverage_set/`` that serves the preference is chosen by the method's own
test rule (:meth:`gim.morl.methods.base.Method.member_for`: ``max w . V``
for OLS and TLO, RFPB's bootstrap for IM-MORL and GIM-MORL) and plays one
deterministic episode (no exploration noise, no learning) from the start of
the test phase's block for that preference: the same protocol episode, so
the same layout (non-stationary runs included) and start pose, through the
protocol's own :class:`~gim.morl.methods.base.EpisodeRecorder`.  A
preference that is not one of the run's test preferences plays the test
phase's first episode.  The test phase itself let the served policy go on
learning online (``protocol.test_learning``); the clip shows the member as
the coverage set kept it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from gim.errors import UserError
from gim.morl.coverage_set import CoverageMember


@dataclass
class FinishedRun:
    """A phase-2 run folder's config and coverage set."""

    folder: Path
    cfg: DictConfig
    members: list[CoverageMember]
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def test_preferences(self) -> list[list[float]]:
        return [list(map(float, p)) for p in self.cfg.protocol.test_preferences]


def decision_caption(decision: int, index: int, name: str) -> str:
    """A clip's caption for GIM-MORL's ``decision``-th choice: the skill numbered as the library (and ``gim skills
    show``) numbers it, from 1, and named (``decision 3: skill 2, move backward``)."""
    return f"decision {decision}: skill {index + 1}, {name.replace('_', ' ')}"


def load_run(folder: str | Path, **overrides: str) -> FinishedRun:
    """Read a finished run folder (UserError, one line, for a missing or incomplete one); ``overrides`` replace
    top-level keys of its config (``skills``, ``runs_dir``: a library that has moved)."""
    from safetensors import SafetensorError

    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"no run folder at {folder}; a run folder is runs/morl/<scenario>/<group>/<method>/seed<N>")
    conf, manifest = folder / "config.yaml", folder / "coverage_set" / "manifest.json"
    if not conf.is_file() or not manifest.is_file():
        raise UserError(f"{folder} holds no finished run (config.yaml and coverage_set/ are written at its end)")
    from gim.config import load_saved_config

    cfg = load_saved_config(conf)
    try:
        meta = json.loads(manifest.read_text())
        summary = json.loads((folder / "summary.json").read_text()) if (folder / "summary.json").is_file() else {}
    except (OSError, ValueError) as exc:
        raise UserError(f"unreadable run folder {folder}: {exc}") from exc
    for key, value in overrides.items():
        cfg[key] = value
    from gim.checkpoint import load_policies

    try:
        policies = load_policies(folder / "coverage_set")
    except (SafetensorError, OSError, ValueError) as exc:
        raise UserError(f"unreadable coverage set {folder / 'coverage_set' / 'policies.safetensors'}: {exc}") from exc
    members = [CoverageMember.from_manifest(m, policies.get(m.get("name"), {})) for m in meta.get("members", [])]
    return FinishedRun(folder, cfg, members, summary)


def check_plays_back(run: FinishedRun, cls) -> None:
    """UserError (one line) for a method whose members are not SB3 actors (CAPQL's conditioned policy)."""
    if not cls.plays_back:
        raise UserError(f"{run.folder}: {run.cfg.method.name}'s coverage set is not played back here (not SB3 actors)")


def parse_weights(text: str) -> np.ndarray:
    """``0.3,0.7`` as an array of weights (UserError, one line, for anything else); checked against a scenario by
    :func:`gim.morl.preflight.check_preference`."""
    try:
        return np.array([float(v) for v in text.split(",")], dtype=np.float64)
    except ValueError as exc:
        raise UserError(f"malformed preference '{text}'; write weights like preference=0.3,0.7") from exc


class CriticsChoice:
    """A member that acts by its critic over the skills (GIM-MORL with ``method.acting=critic``): ``obs -> the
    centre of the best skill's interval``, as :meth:`gim.morl.hddpg.SkillCriticHDDPG.greedy_actions` serves it."""

    def __init__(self, q) -> None:
        self.q = q
        self.n_skills = int(q[-1].out_features)

    def __call__(self, obs):
        import torch

        from gim.morl.hddpg import skill_centre

        with torch.no_grad():
            return skill_centre(self.q(obs.float()).argmax(dim=1, keepdim=True), self.n_skills)


class CandidatesChoice:
    """A member that acts by its critic over continuous actions (IM-MORL, OLS, TLO with ``method.acting=critic``):
    ``obs -> the critic's best of the actor's action and the grid {-1, 0, 1}^d``, as
    :meth:`gim.morl.critic_acting.CriticActing.greedy_actions` serves it, scored by ``objective`` (the critic's
    outputs, batch x outputs -> batch; None: its one value)."""

    def __init__(self, mu, q, objective=None) -> None:
        from gim.morl.critic_acting import action_grid

        self.mu, self.q = mu, q
        self.objective = objective or (lambda out: out[:, 0])
        self.grid = action_grid(int(q[0].in_features) - int(mu[0].in_features))

    def __call__(self, obs):
        import torch

        from gim.morl.critic_acting import best_candidates

        obs = obs.float()
        with torch.no_grad():
            return best_candidates(
                obs, self.mu(obs), self.grid, lambda o, a: self.objective(self.q(torch.cat([o, a], dim=1)))
            )


def critic_network(params: dict[str, Any]):
    """A member's critic (``critic.qf0``: Linear-ReLU ..., Linear), over the skills or over (state, action)."""
    from torch import nn

    qf = {k[len("critic.qf0.") :]: v for k, v in params.items() if k.startswith("critic.qf0.")}
    layers = sorted(int(k.split(".")[0]) for k in qf if k.endswith(".weight"))
    modules: list[nn.Module] = []
    for j, i in enumerate(layers):
        out_features, in_features = qf[f"{i}.weight"].shape
        modules.append(nn.Linear(in_features, out_features))
        if j < len(layers) - 1:
            modules.append(nn.ReLU())
    net = nn.Sequential(*modules)
    net.load_state_dict(qf)  # SB3's create_mlp: a Linear at every even index, as here
    net.eval()
    return net


def critic_from_params(params: dict[str, Any]) -> CriticsChoice:
    """The critic over the skills (``critic.qf0``) of a member's parameters, as the policy it is."""
    return CriticsChoice(critic_network(params))


def actor_from_params(params: dict[str, Any], objective=None):
    """The deterministic actor (SB3's ``actor.mu``: Linear-ReLU ..., Linear-Tanh) of a member's parameters.  A
    member that keeps its critic (``method.acting=critic``) acts by it: over the skills (a critic of the state
    alone, :class:`CriticsChoice`), or over continuous actions (a critic of state and action,
    :class:`CandidatesChoice`, scored by ``objective``: the method's :meth:`~gim.morl.methods.base.Method.
    acting_objective`)."""
    if not any(k.startswith("critic.qf0.") for k in params):
        return mu_from_params(params)
    q = critic_network(params)
    if not any(k.startswith("actor.mu.") for k in params):  # the critic alone: over the skills (GIM-MORL)
        return CriticsChoice(q)
    mu = mu_from_params(params)
    if int(q[0].in_features) == int(mu[0].in_features):  # a critic of the state alone: over the skills
        return CriticsChoice(q)
    return CandidatesChoice(mu, q, objective)


def mu_from_params(params: dict[str, Any]):
    """The deterministic actor alone (SB3's ``actor.mu``: Linear-ReLU ..., Linear-Tanh) of a member's parameters,
    whatever the member acts by."""
    from gim.skills.library import actor_network

    mu = {k[len("actor.mu.") :]: v for k, v in params.items() if k.startswith("actor.mu.")}
    layers = sorted(int(k.split(".")[0]) for k in mu if k.endswith(".weight"))
    if not layers:
        raise UserError("a coverage-set member has no actor weights")
    shapes = [tuple(mu[f"{i}.weight"].shape) for i in layers]  # (out, in)
    net = actor_network(shapes[0][1], shapes[-1][0], [s[0] for s in shapes[:-1]])
    net.load_state_dict(mu)
    net.eval()
    return net


def run_skill_line(run: FinishedRun, library) -> list[int]:
    """The library indices of the run's skill line (HDDPG's action decodes to them): as the run recorded it in
    ``skill_choices.json``, else as its config makes it (``method.skill_order``)."""
    f = run.folder / "skill_choices.json"
    names = None
    if f.is_file():
        try:
            names = json.loads(f.read_text()).get("line")
        except (OSError, ValueError, AttributeError):
            names = None
    if not names:
        from omegaconf import OmegaConf

        from gim.morl.methods.gim_morl import skill_line

        saved = OmegaConf.load(run.folder / "config.yaml") if (run.folder / "config.yaml").is_file() else None
        if saved is not None and OmegaConf.select(saved, "method.skill_order", default=None) is None:
            names = list(library.names)  # a run from before the skill line was a choice: the table's order
        else:
            names = skill_line(run.cfg, library)
    unknown = [n for n in names if n not in library.names]
    if unknown:
        raise UserError(f"{run.folder}: its skill line names skills the library lacks ({', '.join(unknown)})")
    return [library.names.index(n) for n in names]


def first_test_episode(cfg: DictConfig, preference: np.ndarray) -> int:
    """The protocol episode that starts the test block of ``preference`` (the test phase's first otherwise)."""
    train, per = int(cfg.protocol.train_episodes), int(cfg.protocol.test_episodes)
    for i, p in enumerate(cfg.protocol.test_preferences):
        if np.allclose(np.asarray(p, dtype=np.float64), preference, atol=1e-9):
            return train + i * per
    return train


@dataclass
class Shown:
    """What :func:`show_run` played."""

    member: str
    episode: int
    steps: int
    vector_return: np.ndarray
    skills: list[str]
    frames: list[np.ndarray]
    objectives: tuple[str, ...] = ()
    layout_moves: int = 0  # the non-stationary layout's moves before the episode (0 when stationary)
    video: Path | None = None


def show_run(
    run: FinishedRun,
    preference: np.ndarray,
    video: Path | None = None,
    every: int = 2,
    fps: float = 10,
    max_frames: int | None = None,
    inches: float | None = None,
    dpi: int | None = None,
) -> Shown:
    """Play one test episode of the member serving ``preference``; write ``video`` when given.

    ``max_frames`` raises ``every`` so that a whole episode fits (a report's small GIF).
    """
    import torch

    from gim.envs import make_env
    from gim.envs.video import FRAME_DPI, FRAME_INCHES, ClipRecorder, record_episode, write_clip
    from gim.morl.hddpg import SkillExecution, decode_skill
    from gim.morl.methods import label, method_class
    from gim.morl.methods.base import EpisodeRecorder
    from gim.morl.preflight import resolve_library
    from gim.morl.protocol import group_name

    cfg = run.cfg
    cls = method_class(cfg.method.name)
    check_plays_back(run, cls)
    member = cls.member_for(run.members, preference)
    if member is None:
        if not cls.learns:
            why = "is a floor (it learns nothing) and keeps no policies"
        else:
            why = "kept no policies" if not run.members else "has no member serving it"
        raise UserError(f"{run.folder}: {cfg.method.name} {why} (preference {preference.tolist()})")
    actor = actor_from_params(member.params, cls.acting_objective(member, cfg))
    library = resolve_library(cfg, "cpu") if cls.uses_skills else None
    if max_frames is not None:
        every = max(every, math.ceil(int(cfg.env.sim.episode_steps) / max(1, max_frames - 1)))
    env = make_env(cfg)
    try:
        recorder = EpisodeRecorder(env, int(cfg.seed))
        recorder.episode = first_test_episode(cfg, preference)
        w = ", ".join(f"{v:.2f}" for v in preference)
        title = (
            f"{label(cfg.method.name)} on {env.scenario.label or env.scenario.name} "
            f"{group_name(bool(cfg.stationary))}, "
            f"seed {int(cfg.seed)}\nP=({w})  member {member.name}{cls.member_legend}"
        )
        clip = ClipRecorder(recorder, every, title=title, inches=inches or FRAME_INCHES, dpi=dpi or FRAME_DPI)
        if library is not None:
            library.check_spaces(env.observation_space, env.action_space)
            m = cfg.method
            line = run_skill_line(run, library)  # the run's own line: its actor's output decodes along it
            top = SkillExecution(clip, library, preference, int(m.skill_steps), float(m.ddpg.gamma), line)
        else:
            top = clip
        chosen: list[str] = []

        def act(obs):
            with torch.no_grad():
                return actor(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1)).numpy()[0]

        def caption(action):
            if library is None:
                return None
            index = top.line[decode_skill(np.asarray(action).reshape(-1)[0], len(top.line))]
            name = library.names[index]
            chosen.append(name)
            return decision_caption(len(chosen), index, name)

        episode = recorder.episode
        frames = record_episode(top, clip, act, caption=caption)
        shown = Shown(
            member.name, episode, clip.steps, clip.vector_return, chosen, frames, clip.objectives, env.layout_moves
        )
    finally:
        env.close()
    if video is not None:
        shown.video = write_clip(frames, video, fps)
    return shown


__all__ = ["FinishedRun", "Shown", "load_run", "parse_weights", "show_run"]
