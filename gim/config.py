"""The structured config schema (dataclasses in Hydra's ConfigStore) and composition.

Every choice DESIGN.md fixes is a field here with DESIGN.md's default; the YAML
under ``conf/`` selects groups (scenario, budget) and may override values.
Unknown keys and values of the wrong type are rejected by the schema, and
:func:`compose` turns Hydra's and OmegaConf's errors into one line that names
the problem and the valid choices (:class:`gim.errors.UserError`).
"""

from __future__ import annotations

import difflib
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import MISSING, DictConfig, OmegaConf

from gim.errors import UserError
from gim.paths import config_dir
from gim.schema import (  # noqa: F401  (the schema's names, importable from here too)
    PAPER_TEST_PREFERENCES,
    ArenaConfig,
    BudgetConfig,
    CameraBackend,
    CameraConfig,
    ComputeConfig,
    EnvConfig,
    GimeSamplerConfig,
    LifelongConfig,
    MethodConfig,
    NonStationaryConfig,
    ObsFormat,
    ProtocolConfig,
    RandomSamplerConfig,
    RobotConfig,
    SamplerConfig,
    ScenarioConfig,
    SensorConfig,
    SimConfig,
    SkillsConfig,
    method_schemas,
)

# ``${mul:a,b}`` in conf/: a product of two integers (the move interval in episodes from one in blocks)
OmegaConf.register_new_resolver("mul", lambda a, b: int(a) * int(b), replace=True)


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


def scenario_schemas() -> dict[str, type[ScenarioConfig]]:
    """Each registered scenario's config schema (its class's ``config_cls``), by name."""
    from gim.envs.scenarios.registry import registry, scenario_class

    return {name: scenario_class(name).config_cls for name in registry()}


#: the (group, name, schema) entries last put into Hydra's ConfigStore, and the store they went into
_registered: tuple[object, tuple] = (None, ())


def register_configs() -> None:
    """Put the schema into Hydra's ConfigStore (idempotent).

    Storing turns each dataclass into a config (about 0.1 s of CPU for them all, once per :func:`compose`), so the
    entries are stored again only when they changed (a scenario or method registered since) or the store did.
    """
    global _registered
    from hydra.core.config_store import ConfigStore

    entries = (
        (None, "gim_schema", GimConfig),
        ("method", "method_schema", MethodConfig),  # a method with no parameters of its own
        ("scenario", "scenario_schema", ScenarioConfig),  # a scenario without parameters
        *(("scenario", f"{name}_schema", schema) for name, schema in scenario_schemas().items()),
        *(("method", f"{name}_schema", schema) for name, schema in method_schemas().items()),
        ("sampler", "gime_schema", GimeSamplerConfig),
        ("sampler", "random_schema", RandomSamplerConfig),
    )
    cs = ConfigStore.instance()
    if _registered == (cs, entries) and "gim_schema.yaml" in cs.repo:
        return
    for group, name, schema in entries:
        cs.store(group=group, name=name, node=schema)
    _registered = (cs, entries)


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
    """One line for a Hydra/OmegaConf composition error, from the exceptions' own fields (the chain of causes):
    a missing group option, an override that does not parse, an unknown key, a value of the wrong type."""
    from hydra.errors import MissingConfigException, OverrideParseException
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, GrammarParseError, ValidationError
    from omegaconf.nodes import BooleanNode, EnumNode, FloatNode, IntegerNode, StringNode

    chain, e = [], exc
    while e is not None and len(chain) < 20:
        chain.append(e)
        e = e.__cause__ or e.__context__
    kinds = {IntegerNode: "integer", FloatNode: "float", BooleanNode: "bool", StringNode: "string"}
    for e in chain:
        if isinstance(e, MissingConfigException) and "/" in str(e.missing_cfg_file or ""):
            group, value = str(e.missing_cfg_file).rsplit("/", 1)
            return f"unknown {group} '{value}'; valid choices: {', '.join(_group_options(group))}"
        if isinstance(e, (OverrideParseException, GrammarParseError)):
            bad = next((o for o in overrides if "=" not in o), overrides[-1] if overrides else "")
            return f"malformed override '{bad}'; write overrides as key=value (e.g. seed=3)"
        if isinstance(e, (ConfigAttributeError, ConfigKeyError)) and e.full_key:
            return _unknown_key(str(e.full_key))
        if isinstance(e, ValidationError) and e.full_key:
            node = e.child_node
            if isinstance(node, EnumNode):
                choices = ", ".join(m.name for m in node.enum_type)
                return f"bad value '{e.value}' for {e.full_key}; valid choices: {choices}"
            if type(node) in kinds and not str(e.value).startswith("$"):
                return f"bad value '{e.value}' for {e.full_key}: expected {kinds[type(node)]}"
    msg = str(exc).strip()
    first = msg.splitlines()[0] if msg else type(exc).__name__
    return f"bad config: {first}"


def _unknown_key(key: str) -> str:
    """One line for an override of a key no schema has: the group's own, or the nearest known keys."""
    known = _known_keys(OmegaConf.structured(GimConfig)) + ["scenario", "sampler", "method"]
    for schema in scenario_schemas().values():
        known += _known_keys(OmegaConf.structured(schema), "scenario.")
    for schema in (GimeSamplerConfig, RandomSamplerConfig):
        known += _known_keys(OmegaConf.structured(schema), "sampler.")
    for schema in method_schemas().values():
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
