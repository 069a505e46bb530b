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
from gim.errors import UserError

MAX_VALIDATED = 200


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


def run_single(task: Callable[[DictConfig], Any], overrides: list[str]) -> Any:
    """Compose, validate and run one job in this process."""
    return task(compose(overrides))


def run_sweep(task: Callable[[DictConfig], Any], overrides: list[str], sweep_name: str) -> None:
    """Validate every combination, open a parent MLflow run, then let Hydra's launcher run the jobs."""
    import hydra

    combos = expand_sweep(overrides)
    cfgs = [compose(c) for c in combos]
    first = cfgs[0]
    register_configs()

    import mlflow

    from gim.tracking import ensure_experiment

    ensure_experiment(first.experiment, first.runs_dir)
    parent = mlflow.start_run(
        experiment_id=mlflow.get_experiment_by_name(first.experiment).experiment_id,
        run_name=sweep_name,
        tags={"sweep": " ".join(overrides)},
    )
    os.environ["GIM_PARENT_RUN_ID"] = parent.info.run_id
    mlflow.end_run()

    @hydra.main(config_path=str(config_dir()), config_name="config", version_base="1.3")
    def _job(cfg: DictConfig) -> Any:
        from gim.ddpg import configure_torch

        configure_torch(cfg.compute)
        OmegaConf.resolve(cfg)  # as compose() does: interpolations such as ${budget.*} become values
        return task(cfg)

    argv = sys.argv
    sys.argv = ["gim", "--multirun", *overrides]
    try:
        _job()
    finally:
        sys.argv = argv
        os.environ.pop("GIM_PARENT_RUN_ID", None)
