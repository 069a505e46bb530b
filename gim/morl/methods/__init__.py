"""The compared methods behind one interface (:class:`gim.morl.methods.base.Method`), and their registry.

The registry is ``conf/method/*.yaml``: each file names a method, its label
in the report, its role (``paper``: a method of the paper's comparison;
``floor``: learns nothing, what a method must beat; ``extension``: the
project's own beyond the paper, compared with GIM-MORL apart from the paper's claims; ``reference``: another
MORL method (CAPQL), compared with GIM-MORL in a family of its own; ``ceiling``: a scripted planner that knows
the objects, the top of the normalised score) and its class
(``target: module:Class``).  Every other part of the project (the config
check, ``gim reproduce``, ``gim report``, the CLI) reads this registry, so a
new method is one file here plus one file in ``conf/method/``.  Reading it
imports nothing heavy; a method's class is imported when it runs.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from functools import lru_cache

from gim.errors import UserError


@dataclass(frozen=True)
class MethodSpec:
    name: str
    label: str
    role: str  # "paper", "floor", "extension", "reference" or "ceiling"
    target: str  # "module:Class"


@lru_cache(maxsize=1)
def _registry(folder: str) -> dict[str, MethodSpec]:
    from pathlib import Path

    from omegaconf import OmegaConf

    out: dict[str, MethodSpec] = {}
    for path in sorted(Path(folder).glob("*.yaml")):
        node = OmegaConf.load(path)
        try:
            spec = MethodSpec(str(node.name), str(node.label), str(node.get("role", "paper")), str(node.target))
        except Exception as exc:  # a registry entry without its name, label or target
            raise UserError(f"{path} must set name, label and target ({exc.__class__.__name__})") from exc
        if spec.name != path.stem:
            raise UserError(f"{path}: name '{spec.name}' must match the file name '{path.stem}'")
        if spec.role not in ("paper", "floor", "extension", "reference", "ceiling"):
            raise UserError(f"{path}: role '{spec.role}' must be paper, floor, extension, reference or ceiling")
        out[spec.name] = spec
    return out


def registry() -> dict[str, MethodSpec]:
    """Every method of ``conf/method/``, by name (sorted)."""
    from gim.paths import config_dir

    return _registry(str(config_dir() / "method"))


def methods(role: str | None = None) -> tuple[str, ...]:
    """The method names, of one role or all; the paper's in the paper's order, GIM-MORL first."""
    order = {"gim_morl": 0, "im_morl": 1, "ols": 2, "tlo": 3, "gim_morl_drift": 4}
    names = [n for n, s in registry().items() if role is None or s.role == role]
    return tuple(sorted(names, key=lambda n: (order.get(n, 9), n)))


def method_key(name: str, option: str, hide: tuple[str, ...] = ()) -> str:
    """A method named on the command line: ``im-morl`` / ``IM-MORL`` / ``im_morl`` -> ``im_morl``.  An unknown
    name is a one-line UserError naming the option and the valid names (hyphenated, less ``hide``)."""
    key = name.strip().lower().replace("-", "_")
    if key not in registry():
        valid = ", ".join(m.replace("_", "-") for m in methods() if m not in hide)
        raise UserError(f"unknown method '{name}' in {option}; valid: {valid}")
    return key


def label(name: str) -> str:
    return registry()[name].label


def method_class(name: str):
    """The Method subclass for a method name."""
    spec = registry().get(name)
    if spec is None:
        raise UserError(f"unknown method '{name}'; valid choices: {', '.join(methods())}")
    module, _, cls = spec.target.partition(":")
    return getattr(importlib.import_module(module), cls)
