"""MLflow records: a SQLite store under ``runs/`` by default, any URI via MLFLOW_TRACKING_URI."""

from __future__ import annotations

import functools
import logging
import os
import shutil
import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf


def tracking_uri(runs_dir: str | Path) -> str:
    """``MLFLOW_TRACKING_URI`` if set, else ``sqlite:///<runs_dir>/mlflow.db`` (absolute)."""
    uri = os.environ.get("MLFLOW_TRACKING_URI")
    if uri:
        return uri
    path = Path(runs_dir).resolve()
    path.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{path / 'mlflow.db'}"


def _quiet() -> None:
    for name in ("mlflow", "alembic", "sqlalchemy"):
        logging.getLogger(name).setLevel(logging.WARNING)
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")


def flat_params(cfg: DictConfig | Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """A nested config as flat ``a.b.c -> value`` strings (MLflow params)."""
    data = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg
    out: dict[str, str] = {}
    for k, v in data.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flat_params(v, f"{key}."))
        else:
            out[key] = str(v)[:500]
    return out


def _sqlite_file(uri: str) -> Path | None:
    """The database file a ``sqlite:///`` URI names (its query string left out); None for any other store."""
    return Path(uri[len("sqlite:///") :].split("?", 1)[0]) if uri.startswith("sqlite:///") else None


@contextmanager
def _store_lock(uri: str) -> Iterator[None]:
    """For a SQLite store, one process at a time (MLflow migrates a new database's schema on first use, and two
    processes doing that at once leave one of them failing with an alembic error).  The lock file sits beside the
    database."""
    db = _sqlite_file(uri)
    if db is None:
        yield
        return
    import fcntl

    lock = db.with_name(db.name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


@functools.lru_cache(maxsize=1)
def provenance() -> dict[str, str]:
    """Tags every MLflow run carries: the package version and, where the code is a git checkout, its commit
    (MLflow's ``mlflow.source.git.commit``) and whether the tree had uncommitted changes."""
    import subprocess

    from gim import __version__

    tags = {"gim.version": __version__}
    here = Path(__file__).resolve().parent
    git_env = dict(os.environ, GIT_OPTIONAL_LOCKS="0")  # never take the index lock from under a user's git
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, cwd=here, env=git_env
        )
        if commit.returncode == 0 and commit.stdout.strip():
            tags["mlflow.source.git.commit"] = commit.stdout.strip()
            dirty = subprocess.run(
                ["git", "status", "--porcelain", "--untracked-files=no"],
                capture_output=True,
                text=True,
                timeout=10,
                cwd=here,
                env=git_env,
            )
            if dirty.returncode == 0:
                tags["gim.git_dirty"] = "true" if dirty.stdout.strip() else "false"
    except (OSError, subprocess.SubprocessError):
        pass
    return tags


#: the config sections each phase's runs log as params (a search on params then finds one phase only)
PHASE_PARAMS = {
    "skills": ("experiment", "seed", "sampler", "budget", "compute", "env", "skill_learning"),
    "morl": (
        "experiment",
        "seed",
        "stationary",
        "skills",
        "budget",
        "compute",
        "env",
        "scenario",
        "method",
        "protocol",
        "skill_learning",  # its tau shapes GIM-MORL's skill line
    ),
}


def _empty_store_template() -> Path:
    """An empty SQLite store at MLflow's newest schema, made once per machine and MLflow version in the user's
    cache (``$XDG_CACHE_HOME/gim-morl`` or ``~/.cache/gim-morl``) by MLflow's own table creation and migrations."""
    import mlflow
    import sqlalchemy
    from mlflow.store.db.utils import _initialize_tables

    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gim-morl"
    template = cache / f"mlflow-{mlflow.__version__}-empty.db"
    if not _migrated(template):
        cache.mkdir(parents=True, exist_ok=True)
        part = cache / f"{template.name}.{os.getpid()}.part"
        engine = sqlalchemy.create_engine(f"sqlite:///{part}")
        try:
            _initialize_tables(engine)
            engine.dispose()
            os.replace(part, template)  # whole or not at all, whoever finishes first
        finally:
            engine.dispose()
            part.unlink(missing_ok=True)
    return template


def _migrated(db: Path) -> bool:
    """Whether ``db`` is a SQLite file holding MLflow's schema revision."""
    import sqlite3

    if not db.is_file():
        return False
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        try:
            return bool(con.execute("SELECT version_num FROM alembic_version").fetchall())
        finally:
            con.close()
    except sqlite3.Error:
        return False


def seed_new_store(uri: str) -> bool:
    """Start a new SQLite store (``uri``'s file missing or empty) as a copy of :func:`_empty_store_template`.

    MLflow would build the same schema by running its migrations, about 1 s of CPU for each new store (and a
    test suite makes hundreds); MLflow then adds its Default experiment on first use, as on a store it migrated
    itself.  Call it under :func:`_store_lock`.  Anything unexpected (an unwritable cache, a changed MLflow
    internal) leaves the store to MLflow; returns whether it seeded."""
    db = _sqlite_file(uri)
    if db is None or (db.is_file() and db.stat().st_size > 0):
        return False
    part = db.with_name(f"{db.name}.{os.getpid()}.part")
    try:
        shutil.copyfile(_empty_store_template(), part)
        os.replace(part, db)
    except Exception as exc:  # noqa: BLE001 (MLflow migrates the store itself, as without the template)
        logging.getLogger(__name__).debug("new store %s left to MLflow's migrations: %s", db, exc)
        part.unlink(missing_ok=True)
        return False
    return True


def ensure_experiment(name: str, runs_dir: str | Path) -> str:
    """Create the experiment once (safe when several processes start on a fresh store); return its id."""
    import mlflow

    _quiet()
    uri = tracking_uri(runs_dir)
    mlflow.set_tracking_uri(uri)
    with _store_lock(uri):
        seed_new_store(uri)
        exp = mlflow.get_experiment_by_name(name)
        if exp is not None:
            return exp.experiment_id
        return mlflow.create_experiment(name, artifact_location=str(Path(runs_dir).resolve() / "mlartifacts"))


def run_exists(run_id: str) -> bool:
    """Whether the current MLflow store holds the run ``run_id`` (not deleted)."""
    import mlflow
    from mlflow.exceptions import MlflowException

    try:
        run = mlflow.tracking.MlflowClient().get_run(run_id)
    except MlflowException:
        return False
    return run.info.lifecycle_stage == "active"


@contextmanager
def mlflow_run(
    cfg: DictConfig,
    run_name: str,
    run_id: str | None = None,
    tags: Mapping[str, str] | None = None,
) -> Iterator[Any]:
    """Start (or resume, given ``run_id``) an MLflow run with the resolved config as params (the sections of
    :data:`PHASE_PARAMS` for the run's ``phase`` tag) and the :func:`provenance` tags."""
    import mlflow

    exp_id = ensure_experiment(cfg.experiment, cfg.runs_dir)
    parent = os.environ.get("GIM_PARENT_RUN_ID")
    all_tags = dict(tags or {})
    from gim.errors import Interrupted

    if run_id is not None and not run_exists(run_id):
        # resumed under another store: a new run here, linked to the one the checkpoint names
        print(
            f"MLflow run {run_id} is not in the store at {mlflow.get_tracking_uri()}: recording the rest in a new "
            f"run there, tagged gim.resumed_from={run_id}",
            file=sys.stderr,
        )
        all_tags["gim.resumed_from"] = run_id
        run_id = None
    if run_id is None:
        all_tags = {**provenance(), **all_tags}
        if parent:
            all_tags["mlflow.parentRunId"] = parent
    else:  # resumed: the commit that started the run stays; the resuming one is recorded beside it
        commit = provenance().get("mlflow.source.git.commit")
        if commit:
            all_tags["gim.resumed_commit"] = commit
    run = mlflow.start_run(run_id=run_id, experiment_id=exp_id, run_name=run_name, tags=all_tags)
    try:
        if run_id is None:
            keys = PHASE_PARAMS.get(all_tags.get("phase", ""))
            params = flat_params({k: cfg[k] for k in keys if k in cfg} if keys else cfg)
            items = list(params.items())
            for i in range(0, len(items), 100):
                mlflow.log_params(dict(items[i : i + 100]))
        yield run
    except Interrupted:  # SIGINT or SIGTERM: the run is KILLED, and resumes later under the same id
        mlflow.end_run(status="KILLED")
        raise
    except BaseException:
        mlflow.end_run(status="FAILED")
        raise
    mlflow.end_run(status="FINISHED")


@contextmanager
def resumable_at(folder: Path, done: Any, unit: str) -> Iterator[None]:
    """On :class:`gim.errors.Interrupted`, say where ``folder``'s run resumes from (``done()``: the finished
    blocks or cycles in its checkpoint)."""
    from gim.errors import Interrupted, clear_interrupted

    try:
        yield
    except Interrupted as exc:
        clear_interrupted()  # it is on its way out: reported once, not raised again
        n = int(done() or 0)
        where = f"after {unit} {n}" if n else "from its start"
        exc.where = exc.where or f"{folder} resumes {where} when the same command runs again"
        raise
