"""The structured config schema (dataclasses in Hydra's ConfigStore) and composition.

Every choice DESIGN.md fixes is a field here with DESIGN.md's default; the YAML
under ``conf/`` selects groups (scenario, budget) and may override values.
Unknown keys and values of the wrong type are rejected by the schema, and
:func:`compose` turns Hydra's and OmegaConf's errors into one line that names
the problem and the valid choices (:class:`gim.errors.UserError`).
"""

from __future__ import annotations

import difflib
import re
import sys
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from omegaconf import MISSING, DictConfig, OmegaConf

from gim.envs.schema import (  # noqa: F401  (the env's schema, part of this one)
    ArenaConfig,
    CameraBackend,
    CameraConfig,
    EnvConfig,
    NonStationaryConfig,
    ObsFormat,
    RobotConfig,
    ScenarioConfig,
    SensorConfig,
    SimConfig,
)
from gim.errors import UserError
from gim.paths import config_dir

# ``${mul:a,b}`` in conf/: a product of two integers (the move interval in episodes from one in blocks)
OmegaConf.register_new_resolver("mul", lambda a, b: int(a) * int(b), replace=True)


class Device(str, Enum):
    auto = "auto"  # CUDA when torch sees a GPU, else the CPU
    cpu = "cpu"
    cuda = "cuda"


@dataclass
class ComputeConfig:
    """Where and how learning runs; every learner, the skill library's actors and the replay buffers follow it."""

    device: Device = Device.auto
    flush_denormal: bool = True  # subnormal floats flushed to 0 (about 11 % of a trained model's state was subnormal)
    lean_update: bool = True  # gim.ddpg.LeanUpdate (bit-identical to SB3's update); false: SB3's own train()


@dataclass
class BudgetConfig:
    name: str = "smoke"
    bench_steps: int = 2000  # env steps per benchmark measurement
    seeds: int = 2  # runs per method, scenario and group in `gim reproduce` (seeds 0 .. n-1)


@dataclass
class DDPGConfig:
    """Stable-Baselines3 DDPG; the actor-critic of the original DDPG (400-300 hidden units)."""

    net_arch: list[int] = field(default_factory=lambda: [400, 300])
    learning_rate: float = 1e-3
    buffer_size: int = 50_000
    learning_starts: int = 300
    batch_size: int = 64
    tau: float = 0.005
    gamma: float = 0.99
    train_freq: int = 1
    gradient_steps: int = 1
    ou_sigma: float = 0.2  # Ornstein-Uhlenbeck exploration noise
    ou_theta: float = 0.15
    ou_dt: float = 1.0  # the OU process's time step: one per control step, as in phase 2 (SB3's default is 1e-2)
    fused_adam: bool = True  # torch's fused Adam (the same algorithm in one kernel; rounding may differ)


@dataclass
class SkillsConfig:
    """Phase 1's learning cycle (paper: 100 cycles x 2500 episodes x 150 steps)."""

    cycles: int = 100
    episodes_per_cycle: int = 2500
    eval_episodes: int = 3  # per skill, after every cycle
    last_cycles: int = 10  # success ratio averaged over the last cycles
    tau: float = 0.3  # m, bounce back's distance and the facing-obstacle start
    ddpg: DDPGConfig = field(default_factory=DDPGConfig)


@dataclass
class SamplerConfig:
    name: str = MISSING


@dataclass
class RandomSamplerConfig(SamplerConfig):
    name: str = "random"


@dataclass
class CompetenceProgressConfig:
    """GIME's machinery (predictor + Q-learner on its learning progress), shared by the preference explorer."""

    lr: float = 0.085
    dropout: float = 0.35
    epochs: int = 5
    bins: int = 10
    q_alpha: float = 0.3
    q_gamma: float = 0.5
    epsilon: float = 0.1
    q_init: float = 0.5


@dataclass
class GimeSamplerConfig(CompetenceProgressConfig, SamplerConfig):
    """GIME: the paper's predictor table, plus the Q-learner's (project) settings."""

    name: str = "gime"


PAPER_TEST_PREFERENCES = [
    [0.66, 0.34],
    [0.33, 0.67],
    [0.28, 0.72],
    [0.54, 0.46],
    [0.68, 0.32],
    [0.44, 0.56],
    [0.88, 0.12],
    [0.65, 0.35],
    [0.48, 0.52],
    [0.71, 0.29],
]  # the paper's table of uniformly sampled user preferences, in order


@dataclass
class ProtocolConfig:
    """Phase 2's protocol (paper: 2500 training episodes, then 10 preferences x 250 test episodes)."""

    train_episodes: int = 2500
    test_episodes: int = 250  # per test preference
    episodes_per_preference: int = 25  # a training block: one preference (OLS: weight, TLO: threshold)
    # OLS and TLO: the deterministic episodes at the end of each training block that measure a policy's value
    # vector; part of the block (every method plays the same episodes); 0: the block's learning episodes' mean
    eval_episodes: int = 5
    # the non-stationary group moves objects every this many training blocks (paper: 100 episodes / 25 per
    # block = 4); conf/config.yaml sets env.nonstationary.every_episodes from it
    blocks_between_moves: int = 4
    # every learner keeps its replay buffer across preference blocks, rewards relabelled with the preference
    # served now (project choice, gim/morl/replay.py); false: empty at every block (Algorithm 2)
    relabel_replay: bool = True
    # testing: the policy serving a test preference goes on learning online with exploration noise, for every
    # method (project reading of the paper's online adaptation); false: served deterministically, no learning
    test_learning: bool = True
    # the preference explorer's candidates w1 in {0, step, ..., 1}; the training phase must have at least twice
    # as many blocks as candidates, so that the explorer chooses rather than tries each once
    preference_step: float = 0.1
    test_preferences: list[list[float]] = field(default_factory=lambda: [list(p) for p in PAPER_TEST_PREFERENCES])


@dataclass
class ExplorerConfig(CompetenceProgressConfig):
    """The IM preference explorer: GIME's predictor and Q-learner over preferences (candidates:
    ``protocol.preference_step``)."""


class MethodRole(str, Enum):
    paper = "paper"  # a method of the paper's comparison
    floor = "floor"  # learns nothing: what a method must beat to count as having learned
    extension = "extension"  # the project's own, beyond the paper: compared with GIM-MORL in a family of its own
    ceiling = "ceiling"  # a scripted planner that knows the objects: what the normalised score divides by


@dataclass
class MethodConfig:
    """Every method's node; ``conf/method/<name>.yaml`` is the registry entry (see gim.morl.methods)."""

    name: str = MISSING
    label: str = MISSING  # how the report names it
    role: MethodRole = MethodRole.paper
    target: str = MISSING  # the Method subclass, "module:Class"


@dataclass
class RFPBMethodConfig(MethodConfig):
    """IM-MORL and GIM-MORL: explorer + RFPB + (H)DDPG."""

    kappa: float = 1.0  # robustness beta = mean - kappa * std
    window: int = 20  # W, the returns window of beta
    explorer: ExplorerConfig = field(default_factory=ExplorerConfig)
    # every phase-2 learner's buffer holds a whole default-budget run (at most 340 x 150 = 51,000 control steps),
    # so no method forgets earlier experience than another (OLS, TLO: the same default below)
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(learning_starts=100, buffer_size=60_000, ou_dt=1.0))


@dataclass
class IMMORLConfig(RFPBMethodConfig):
    name: str = "im_morl"


class HDDPGCritic(str, Enum):
    continuous = "continuous"  # Q(s, a) of the actor's continuous output (Algorithm 2)
    skills = "skills"  # Q(s, .) over the skills, max over skills in the TD target (the paper's TD error)


class SkillOrder(str, Enum):
    paper = "paper"  # the skill line in the paper's table order
    behaviour = "behaviour"  # neighbours behave alike, idle skills dropped (gim.skills.check.behaviour_order)


@dataclass
class GIMMORLConfig(RFPBMethodConfig):
    name: str = "gim_morl"
    skill_steps: int = 5  # control steps per chosen skill
    # the order of the skills along HDDPG's one continuous action (the project's choice, measured: docs/results.md;
    # the paper is silent)
    skill_order: SkillOrder = SkillOrder.behaviour
    # HDDPG's OU noise: its stationary standard deviation in intervals of the skill line (one is 2 / n wide)
    noise_bins: float = 0.5
    # HDDPG's critic: Q(s, a) of the continuous skill value (Algorithm 2's target), or Q(s, .) over the skills
    # with the max over skills in the target (the paper's TD error, eq. delta; gim.morl.hddpg.SkillCriticHDDPG).
    # The project's default is `skills`: the continuous critic saturated the actor (docs/results.md)
    critic: HDDPGCritic = HDDPGCritic.skills


class DriftDetector(str, Enum):
    none = "none"  # the paper's GIM-MORL
    adwin = "adwin"  # river.drift.ADWIN
    page_hinkley = "page_hinkley"  # river.drift.PageHinkley


class DriftStreams(str, Enum):
    both = "both"
    observations = "observations"  # per-episode observation summaries only
    returns = "returns"  # the served policy's scalarised returns per preference region only


@dataclass
class DriftConfig:
    """The drift detector of drift-aware GIM-MORL (``gim.morl.drift``), one per stream."""

    detector: DriftDetector = DriftDetector.adwin
    streams: DriftStreams = DriftStreams.both
    # ADWIN's confidence (river's default 0.002 found a 6-sd drop of a unit-range stream after a median 64 episodes
    # and missed 16 of 50; 0.05: a median 34, at most 69, 1 missed, and no false alarm in 20,000 steady episodes)
    adwin_delta: float = 0.05
    adwin_clock: int = 1  # ADWIN checks for a cut after every episode
    min_window: int = 5  # ADWIN: the shortest sub-window either side of a cut
    grace_period: int = 10  # episodes a stream is watched before its first alarm (PH: min_instances)
    ph_delta: float = 0.005  # Page-Hinkley's tolerated drift of the mean
    ph_threshold: float = 8.0  # Page-Hinkley's alarm threshold (streams are in [0, 1]; 8: 0.07 false alarms / 100)
    recheck: int = 3  # post-alarm returns after which a stored policy that lost robustness is dropped
    # the observation features watched (gim.morl.drift.EpisodeSummary's names); empty: all of them
    features: list[str] = field(default_factory=list)


@dataclass
class GIMMORLDriftConfig(GIMMORLConfig):
    """GIM-MORL that notices when the world changes (the paper's future work; the project's extension)."""

    name: str = "gim_morl_drift"
    drift: DriftConfig = field(default_factory=DriftConfig)


@dataclass
class LifelongConfig:
    """``gim lifelong run``: one robot in one world; the scenario's objects appear, a drift alarm starts phase 2."""

    appear_episode: int = 60  # the robot's episode (practice and evaluation alike) at which the objects appear
    max_episodes: int = 400  # phase 1 stops here if no alarm came (phase 2 then never starts)
    method: str = "gim_morl"  # phase 2's method, with the skill library learned so far
    # objects appearing show as objects in view (0 in the static arena): Page-Hinkley finds that step within a few
    # episodes, where ADWIN needs tens (measured: README)
    drift: DriftConfig = field(
        default_factory=lambda: DriftConfig(
            detector=DriftDetector.page_hinkley,
            streams=DriftStreams.observations,
            ph_threshold=3.0,
            features=["objects_in_view"],
        )
    )


@dataclass
class GimConfig:
    """The root of the composed config."""

    scenario: ScenarioConfig = MISSING
    sampler: SamplerConfig = MISSING
    method: MethodConfig = MISSING
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)
    budget: BudgetConfig = field(default_factory=BudgetConfig)
    env: EnvConfig = field(default_factory=EnvConfig)
    skill_learning: SkillsConfig = field(default_factory=SkillsConfig)
    compute: ComputeConfig = field(default_factory=ComputeConfig)
    lifelong: LifelongConfig = field(default_factory=LifelongConfig)
    skills: str | None = None  # path of a skill library (phase 2); default: the newest one
    seed: int = 0
    stationary: bool = True
    runs_dir: str = "runs"
    experiment: str = "gim-morl"  # MLflow experiment name


@dataclass
class OLSConfig(MethodConfig):
    """Optimistic linear support with a DDPG per corner weight."""

    name: str = "ols"
    epsilon: float = 1e-3  # the corner search ends when no corner weight can improve more (then: reuse)
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(learning_starts=100, buffer_size=60_000, ou_dt=1.0))


@dataclass
class TLOConfig(MethodConfig):
    """Thresholded lexicographic ordering with a vector-critic DDPG, one policy per threshold."""

    name: str = "tlo"
    c: float = 0.01  # actor objective min(Q_primary, tau) + c * Q_secondary
    ddpg: DDPGConfig = field(default_factory=lambda: DDPGConfig(learning_starts=100, buffer_size=60_000, ou_dt=1.0))


@dataclass
class RandomSkillsConfig(MethodConfig):
    """A floor (not the paper's): uniformly random skill choices, no learning."""

    name: str = "random_skills"
    skill_steps: int = 5
    # the skills it draws from: GIM-MORL's default skill line (behaviour: idle skills dropped), so the floor picks
    # among the skills GIM-MORL may pick
    skill_order: SkillOrder = SkillOrder.behaviour


METHOD_SCHEMAS: dict[str, type[MethodConfig]] = {
    "gim_morl": GIMMORLConfig,
    "gim_morl_drift": GIMMORLDriftConfig,
    "im_morl": IMMORLConfig,
    "ols": OLSConfig,
    "tlo": TLOConfig,
    "random_skills": RandomSkillsConfig,
}


def scenario_schemas() -> dict[str, type[ScenarioConfig]]:
    """Each registered scenario's config schema (its class's ``config_cls``), by name."""
    from gim.envs.scenarios.registry import registry, scenario_class

    return {name: scenario_class(name).config_cls for name in registry()}


def register_configs() -> None:
    """Put the schema into Hydra's ConfigStore (idempotent)."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(name="gim_schema", node=GimConfig)
    cs.store(group="method", name="method_schema", node=MethodConfig)  # a method with no parameters of its own
    cs.store(group="scenario", name="scenario_schema", node=ScenarioConfig)  # a scenario without parameters
    for name, schema in scenario_schemas().items():
        cs.store(group="scenario", name=f"{name}_schema", node=schema)
    for name, schema in METHOD_SCHEMAS.items():
        cs.store(group="method", name=f"{name}_schema", node=schema)
    cs.store(group="sampler", name="gime_schema", node=GimeSamplerConfig)
    cs.store(group="sampler", name="random_schema", node=RandomSamplerConfig)


def _group_options(group: str) -> list[str]:
    folder = config_dir() / group
    return sorted(p.stem for p in folder.glob("*.yaml"))


def _known_keys(cfg: Any, prefix: str = "") -> list[str]:
    keys: list[str] = []
    if isinstance(cfg, DictConfig):
        for k in cfg.keys():
            full = f"{prefix}{k}"
            keys.append(full)
            keys.extend(_known_keys(cfg._get_node(k), f"{full}."))
    return keys


def _explain(exc: Exception, overrides: list[str]) -> str:
    """One line for a Hydra/OmegaConf composition error."""
    parts, e = [], exc
    while e is not None:
        parts.append(str(e))
        e = e.__cause__ or e.__context__
    msg = "\n".join(parts)
    m = re.search(r"Could not find '([\w/]+)/([^']*)'", msg)
    if m:
        group, value = m.group(1), m.group(2)
        opts = _group_options(group)
        return f"unknown {group} '{value}'; valid choices: {', '.join(opts)}"
    m = re.search(r"Could not override '([^']+)'", msg) or re.search(r"Key '([^']+)' is not in struct", msg)
    if m:
        key = m.group(1)
        known = _known_keys(OmegaConf.structured(GimConfig)) + ["scenario", "sampler", "method"]
        for schema in scenario_schemas().values():
            known += _known_keys(OmegaConf.structured(schema), "scenario.")
        for schema in (GimeSamplerConfig, RandomSamplerConfig):
            known += _known_keys(OmegaConf.structured(schema), "sampler.")
        for schema in METHOD_SCHEMAS.values():
            known += _known_keys(OmegaConf.structured(schema), "method.")
        known = sorted(set(known))
        if key in known:
            group = key.split(".")[0]
            return f"config key '{key}' does not exist for the chosen {group}"
        close = difflib.get_close_matches(key, known, n=3)
        hint = (
            f"did you mean {', '.join(repr(c) for c in close)}?"
            if close
            else ("top-level keys: " + ", ".join(sorted(k for k in known if "." not in k)))
        )
        return f"unknown config key '{key}'; {hint}"
    m = re.search(r"Value '([^']*)' (?:of type '\w+' )?could not be converted to (\w+)", msg) or (
        re.search(r"Value '([^$'][^']*)' is not a valid (\w+)", msg)
    )
    if m is None:
        m = re.search(r"Invalid value '([^']*)', expected one of \[([^\]]*)\]", msg)
        if m:
            key = re.search(r"full_key: ([\w.]+)", msg)
            where = key.group(1) if key else "a key"
            return f"bad value '{m.group(1)}' for {where}; valid choices: {m.group(2)}"
    if m:
        key = re.search(r"full_key: ([\w.]+)", msg)
        where = key.group(1) if key else "a key"
        return f"bad value '{m.group(1)}' for {where}: expected {m.group(2).lower()}"
    if "Error parsing override" in msg or "mismatched input" in msg or "no viable alternative" in msg:
        bad = next((o for o in overrides if "=" not in o), overrides[-1] if overrides else "")
        return f"malformed override '{bad}'; write overrides as key=value (e.g. seed=3)"
    first = msg.strip().splitlines()[0] if msg.strip() else type(exc).__name__
    return f"bad config: {first}"


def compose(overrides: list[str] | None = None, config_name: str = "config") -> DictConfig:
    """Compose ``conf/<config_name>.yaml`` with ``key=value`` overrides, validated.

    Raises :class:`UserError` with one line on any bad input.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    overrides = list(overrides or [])
    for o in overrides:
        if "=" not in o:
            raise UserError(f"malformed override '{o}'; write overrides as key=value (e.g. seed=3)")
    register_configs()
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            cfg = hydra_compose(config_name=config_name, overrides=overrides)
        OmegaConf.resolve(cfg)
        # touch every value so that interpolation and type errors surface here
        OmegaConf.to_container(cfg, throw_on_missing=True)
    except UserError:
        raise
    except Exception as exc:  # Hydra and OmegaConf raise many kinds; all are bad input here
        raise UserError(_explain(exc, overrides)) from exc
    finally:
        GlobalHydra.instance().clear()
    check_values(cfg)
    return cfg


#: counts that must be at least 1 (a run with none of them would do nothing, or divide by zero)
POSITIVE = (
    "protocol.blocks_between_moves",  # first: env.nonstationary.every_episodes is made from it
    "budget.seeds",
    "budget.bench_steps",
    "env.sim.episode_steps",
    "env.sim.substeps",
    "env.nonstationary.every_episodes",
    "skill_learning.cycles",
    "skill_learning.episodes_per_cycle",
    "skill_learning.eval_episodes",
    "skill_learning.last_cycles",
    "protocol.train_episodes",
    "protocol.test_episodes",
    "protocol.episodes_per_preference",
)
#: counts that may be 0
NON_NEGATIVE = ("protocol.eval_episodes",)


def check_values(cfg: DictConfig) -> None:
    """Values a schema's types cannot refuse (UserError, one line)."""
    if int(cfg.seed) < 0:
        raise UserError(f"seed must be a non-negative integer (got {cfg.seed})")
    for key in POSITIVE:
        value = OmegaConf.select(cfg, key)
        if value is not None and int(value) < 1:
            raise UserError(f"{key} must be at least 1 (got {value})")
    for key in NON_NEGATIVE:
        value = OmegaConf.select(cfg, key)
        if value is not None and int(value) < 0:
            raise UserError(f"{key} must be at least 0 (got {value})")
    if not 0 < float(cfg.env.nonstationary.fraction) <= 1:
        raise UserError(f"env.nonstationary.fraction must be in (0, 1] (got {cfg.env.nonstationary.fraction})")
    if "runs_dir" in cfg and not str(cfg.runs_dir).strip():
        raise UserError("runs_dir must not be empty (it would write into the current folder)")
    from gim.ranges import check_ranges

    check_ranges(OmegaConf.to_container(cfg, resolve=True))


def _drop_unknown(saved: DictConfig, base: DictConfig, prefix: str = "") -> list[str]:
    """Remove from ``saved`` (in place) the keys ``base`` has no place for (a config of an older commit);
    returns their dotted names.  Open mappings of the schema (a dict-typed field) keep every key."""
    dropped = []
    for key in list(saved.keys()):
        full = f"{prefix}{key}"
        if key not in base:
            if OmegaConf.is_struct(base) or OmegaConf.get_type(base) is not dict:
                dropped.append(full)
                del saved[key]
            continue
        a, b = saved.get(key), base.get(key)
        if isinstance(a, DictConfig) and isinstance(b, DictConfig):
            dropped += _drop_unknown(a, b, f"{full}.")
    return dropped


def load_saved_config(path: Path) -> DictConfig:
    """A run folder's ``config.yaml`` through the CLI's schema: composed afresh from its method, scenario, sampler
    and budget choices, with the file's values merged on top (so a hand-edited type, an unknown key or an
    out-of-range value is one line, as on the command line)."""
    try:
        saved = OmegaConf.load(path)
    except (OSError, ValueError) as exc:
        raise UserError(f"unreadable config {path}: {exc}") from exc
    if not isinstance(saved, DictConfig):
        raise UserError(f"unreadable config {path}: not a mapping")
    choices = []
    for group in ("method", "scenario", "budget", "sampler"):
        name = OmegaConf.select(saved, f"{group}.name", default=None)
        if name is not None:
            choices.append(f"{group}={name}")
    base = compose(choices)
    dropped = _drop_unknown(saved, base)
    if dropped:
        print(f"{path}: keys the current schema lacks, left out: {', '.join(dropped)}", file=sys.stderr)
    try:
        merged = OmegaConf.merge(base, saved)
    except Exception as exc:  # OmegaConf's validation errors: a value of the wrong type, a key the schema lacks
        key = getattr(exc, "full_key", None)
        raise UserError(f"bad config {path}: {key + ': ' if key else ''}{str(exc).splitlines()[0]}") from exc
    check_values(merged)
    return merged


def to_object(node: Any) -> Any:
    """A config node as its schema dataclass instance."""
    return OmegaConf.to_object(node)
