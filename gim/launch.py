"""Running a task once (Hydra compose) or as a sweep (Hydra multirun and its launchers).

``-m`` hands the overrides to Hydra's own multirun, so ``hydra/launcher=joblib``
(local processes) and ``hydra/launcher=submitit_slurm`` / ``submitit_local``
work unchanged.  Every combination of a sweep is composed and validated first,
so a bad value fails with one line before any job starts.  A parent MLflow run
is opened for the sweep; each job's run is its child.
"""

from __future__ import annotations

import itertools
import os
import sys
from collections.abc import Callable
from typing import Any

from omegaconf import DictConfig, OmegaConf

from gim.config import compose, config_dir, register_configs
from gim.errors import UserError, check_interrupted

MAX_VALIDATED = 100_000  # combinations checked before a sweep starts (a guard against a runaway product)


def expand_sweep(overrides: list[str]) -> list[list[str]]:
    """Every combination of a sweep's ``key=a,b`` overrides, as plain override lists."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except Exception as exc:
        raise UserError(f"malformed override: {str(exc).splitlines()[0]}") from exc
    choices: list[list[str]] = []
    for o in parsed:
        key = o.get_key_element()
        if key.startswith("hydra") or key.startswith("hydra/"):
            continue
        if o.is_sweep_override():
            choices.append([f"{key}={v}" for v in o.sweep_string_iterator()])
        else:
            choices.append([o.input_line])
    return [list(c) for c in itertools.islice(itertools.product(*choices), MAX_VALIDATED)]


def launcher_of(overrides: list[str]) -> str | None:
    """The ``hydra/launcher=NAME`` of a sweep's overrides, or None."""
    for o in overrides:
        if o.startswith("hydra/launcher="):
            return o.split("=", 1)[1]
    return None


def check_launcher(name: str | None) -> None:
    """Refuse a launcher Hydra does not have (one line), before a parent MLflow run is opened."""
    if name is None:
        return
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    register_configs()
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            options = GlobalHydra.instance().config_loader().get_group_options("hydra/launcher")
    finally:
        GlobalHydra.instance().clear()
    if name not in options:
        raise UserError(f"unknown launcher '{name}'; valid choices: {', '.join(options)}")


def validated_sweep(combos: list[list[str]], preflight: Callable[[DictConfig], None] | None) -> list[DictConfig]:
    """Every job of a sweep checked before the first runs: each combination composed (the seeds of one
    otherwise equal combination share one composition, each seed checked as an integer of at least 0, unless a
    value interpolates), and
    ``preflight`` (what a job checks at its start: budget, skill library...) on each distinct composition."""
    by_rest: dict[tuple[str, ...], list[str]] = {}
    for combo in combos:
        seeds = [o for o in combo if o.startswith("seed=")]
        rest = tuple(o for o in combo if not o.startswith("seed="))
        if any("${" in o for o in rest):  # a value may depend on the seed (skills=.../seed${seed}/...)
            by_rest.setdefault(tuple(combo), []).append("")
            continue
        by_rest.setdefault(rest, []).extend(seeds or [""])
    cfgs = []
    for rest, seeds in by_rest.items():
        first = [*rest, seeds[0]] if seeds[0] else list(rest)
        cfg = compose(first)
        for seed in seeds[1:]:
            if not seed:
                continue  # the same combination again (no seed in it)
            value = seed.split("=", 1)[1]
            if not value.isdigit():
                compose([*rest, seed])  # the composition's own one-line refusal
                raise UserError(f"seed must be a non-negative integer (got {value})")
        if preflight is not None:
            preflight(cfg)
        cfgs.append(cfg)
    return cfgs


def run_single(task: Callable[[DictConfig], Any], overrides: list[str]) -> Any:
    """Compose, validate and run one job in this process."""
    return task(compose(overrides))


def run_sweep(
    task: Callable[[DictConfig], Any],
    overrides: list[str],
    sweep_name: str,
    preflight: Callable[[DictConfig], None] | None = None,
) -> None:
    """Validate every job (composition, the launcher, ``preflight``), open a parent MLflow run, then let Hydra's
    launcher run the jobs."""
    import hydra

    check_launcher(launcher_of(overrides))
    cfgs = validated_sweep(expand_sweep(overrides), preflight)
    first = cfgs[0]
    register_configs()

    import mlflow

    from gim.tracking import ensure_experiment, provenance

    ensure_experiment(first.experiment, first.runs_dir)
    parent = mlflow.start_run(
        experiment_id=mlflow.get_experiment_by_name(first.experiment).experiment_id,
        run_name=sweep_name,
        tags={"sweep": " ".join(overrides), **provenance()},
    )
    os.environ["GIM_PARENT_RUN_ID"] = parent.info.run_id
    mlflow.end_run()

    @hydra.main(config_path=str(config_dir()), config_name="config", version_base="1.3")
    def _job(cfg: DictConfig) -> Any:
        # the task sets its worker's torch threads and resolves its device itself (run_protocol, SkillTrainer)
        OmegaConf.resolve(cfg)  # as compose() does: interpolations such as ${budget.*} become values
        check_interrupted()  # a sweep run in this process: no job starts after a swallowed signal
        return task(cfg)

    argv = sys.argv
    sys.argv = ["gim", "--multirun", *overrides]
    try:
        _job()
    finally:
        sys.argv = argv
        os.environ.pop("GIM_PARENT_RUN_ID", None)
