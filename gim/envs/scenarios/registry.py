"""The scenario registry: ``conf/scenario/*.yaml``, each naming its :class:`~gim.envs.scenarios.base.Scenario`.

Each file is a scenario's config node: ``name`` (the ``scenario=`` option),
``target`` (``module:Class``) and the scenario's parameters.  The class says
the rest: its Gymnasium id, objective names, report label, config schema,
how its zones are drawn, whether phase 2 compares methods on it.  The config
check, the env ids, ``gim reproduce``, ``gim report``, the CLI and the
pictures all read this registry, so a new scenario is one module with one
class plus one file in ``conf/scenario/`` (README: "A scenario of your own").
Reading it imports the scenario modules, which import nothing heavy
(numpy, the config schema); PyBullet comes with the env.
"""

from __future__ import annotations

import importlib
from functools import lru_cache
from typing import TYPE_CHECKING

from gim.errors import UserError

if TYPE_CHECKING:
    from gim.envs.scenarios.base import Scenario


@lru_cache(maxsize=4)
def _registry(folder: str) -> dict[str, str]:
    from pathlib import Path

    from omegaconf import OmegaConf

    out: dict[str, str] = {}
    for path in sorted(Path(folder).glob("*.yaml")):
        node = OmegaConf.load(path)
        name, target = node.get("name"), node.get("target")
        if not name or not target or ":" not in str(target):
            raise UserError(f"{path} must set name and target (module:Class of its Scenario)")
        if name != path.stem:
            raise UserError(f"{path}: name '{name}' must match the file name '{path.stem}'")
        out[str(name)] = str(target)
    return out


def registry() -> dict[str, str]:
    """Every scenario of ``conf/scenario/``: name -> ``module:Class``."""
    from gim.paths import config_dir

    return _registry(str(config_dir() / "scenario"))


@lru_cache(maxsize=32)
def _load(target: str) -> type[Scenario]:
    from gim.envs.scenarios.base import Scenario

    module, _, cls = target.partition(":")
    try:
        found = getattr(importlib.import_module(module), cls)
    except (ImportError, AttributeError) as exc:
        raise UserError(f"scenario target '{target}' cannot be imported: {exc}") from exc
    if not (isinstance(found, type) and issubclass(found, Scenario)):
        raise UserError(f"scenario target '{target}' is not a Scenario subclass")
    return found


def scenario_class(name: str) -> type[Scenario]:
    """The Scenario subclass registered under ``name`` (UserError for an unknown one)."""
    targets = registry()
    if name not in targets:
        raise UserError(f"unknown scenario '{name}'; valid choices: {', '.join(sorted(targets))}")
    cls = _load(targets[name])
    if cls.name != name:
        raise UserError(f"{targets[name]} says its name is '{cls.name}', but conf/scenario/{name}.yaml names it")
    return cls


def scenarios(compared: bool | None = True) -> tuple[str, ...]:
    """Scenario names: the ones phase 2 compares methods on (``compared=True``, the paper's in the paper's
    order: SAR, TS, RG, then any others), the others (the skill arena), or all (``None``)."""
    names = [n for n in registry() if compared is None or scenario_class(n).compared == compared]
    return tuple(sorted(names, key=lambda n: (scenario_class(n).order, n)))


def label(name: str) -> str:
    """The scenario's short name in reports (``TS``)."""
    return scenario_class(name).label


def env_ids() -> dict[str, str]:
    """Scenario name -> Gymnasium id."""
    return {n: scenario_class(n).env_id for n in registry()}
