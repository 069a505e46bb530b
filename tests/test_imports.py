"""The import graph of ``gim/``: floors from the ground up, no cycle, no import upward.

Every ``from gim... import`` and ``import gim...`` in every module counts, at module level or inside a function.
The floors, lowest first:

- the ground: pure metrics and statistics, the config schema of the learners and the phases, errors, paths, the
  run folders, the learner (``ddpg``, its batched
  form), checkpoints, MLflow tracking: modules that import only each other;
- ``gim/envs`` (the simulation and the scenarios);
- ``gim/config.py`` (the whole schema, composed from the envs' and the rest);
- ``gim/skills`` (phase 1), then ``gim/morl`` (phase 2), then ``gim/evaluation`` (the report);
- the drivers: the CLI, the benchmarks, ``gim reproduce``, the launcher, ``gim lifelong``.

A module may import its own floor or any floor below it.  The package's ``gim.register()`` is the public door
to the envs' ids and is not counted as a dependency of the floors that import ``gim.__version__``.
"""

import ast
from pathlib import Path

import pytest

import gim

ROOT = Path(gim.__file__).parent
FLOORS = [
    # the ground
    {"errors", "paths", "runs", "ranges", "schema", "metrics", "stats", "device", "ddpg_step", "ddpg", "batched_ddpg"}
    | {"checkpoint", "tracking", ""},
    {"envs"},
    {"config"},
    {"skills"},
    {"morl"},
    {"evaluation"},
    {"cli", "bench", "reproduce", "launch", "lifelong"},
]


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _unit(module: str) -> str:
    """``gim.envs.sim`` -> ``envs``; ``gim.config`` -> ``config``; ``gim`` -> ``""``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _floor(unit: str) -> int:
    found = [i for i, f in enumerate(FLOORS) if unit in f]
    assert found, f"gim/{unit} is on no floor: add it to FLOORS in {__file__}"
    return found[0]


def import_edges() -> set[tuple[str, str]]:
    """``(importing module, imported gim module)`` for every import in ``gim/``."""
    edges = set()
    for path in ROOT.rglob("*.py"):
        here = _module(path)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "gim":
                targets = [node.module]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.split(".")[0] == "gim"]
            else:
                continue
            edges.update((here, t) for t in targets if here != "gim")  # gim.register(): the public door
    return edges


def test_no_module_imports_a_floor_above_its_own():
    upward = sorted(
        f"{a} -> {b}" for a, b in import_edges() if _floor(_unit(b)) > _floor(_unit(a)) and _unit(a) != _unit(b)
    )
    assert upward == [], "imports upward:\n" + "\n".join(upward)


def test_the_units_import_graph_has_no_cycle():
    graph: dict[str, set[str]] = {}
    for a, b in import_edges():
        if _unit(a) != _unit(b):
            graph.setdefault(_unit(a), set()).add(_unit(b))
    seen, stack = set(), []

    def visit(u):
        if u in stack:
            raise AssertionError("import cycle: " + " -> ".join([*stack[stack.index(u) :], u]))
        if u in seen:
            return
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            visit(v)
        stack.pop()
        seen.add(u)

    for u in sorted(graph):
        visit(u)


def test_the_check_sees_an_upward_import_and_a_cycle(tmp_path):
    """The same check on a hand-made package: an env module importing the report is refused."""
    pkg = tmp_path / "gim"
    (pkg / "envs").mkdir(parents=True)
    (pkg / "evaluation").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "envs" / "__init__.py").write_text("")
    (pkg / "evaluation" / "__init__.py").write_text("")
    (pkg / "envs" / "sim.py").write_text("def f():\n    from gim.evaluation.report import build\n")
    (pkg / "evaluation" / "report.py").write_text("from gim.envs.sim import f\n")
    global ROOT
    saved, ROOT = ROOT, pkg
    try:
        edges = import_edges()
        assert ("gim.envs.sim", "gim.evaluation.report") in edges
        with pytest.raises(AssertionError, match="gim.envs.sim -> gim.evaluation.report"):
            test_no_module_imports_a_floor_above_its_own()
        with pytest.raises(AssertionError, match="import cycle: envs -> evaluation -> envs"):
            test_the_units_import_graph_has_no_cycle()
    finally:
        ROOT = saved
