"""Run folders shared by phase 1 and phase 2: seeds derived from integers, the resume state, config hashes.

A long run writes ``<run folder>/checkpoint/state.json`` after every block
(phase 1: cycle), atomically, with the hash of the config that decides its
results; a run started again reads it and continues, or refuses when the
folder holds a run with another config.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from gim.errors import UserError

STATE = "state.json"


def stream_seed(*parts: int) -> int:
    """A 32-bit seed derived from integers (run seed, cycle, purpose, ...)."""
    return int(np.random.SeedSequence([int(p) for p in parts]).generate_state(1)[0])


def config_hash(cfg: DictConfig, keys: tuple[str, ...], drop: tuple[str, ...] = (), **extra: str) -> str:
    """Hash of the config nodes ``keys`` (resolved against the root) less the dotted sub-keys ``drop``, plus
    ``extra`` strings."""
    full = OmegaConf.to_container(cfg, resolve=True)
    part = {k: full[k] for k in keys}
    for dotted in drop:
        head, _, tail = dotted.partition(".")
        if isinstance(part.get(head), dict):
            part[head] = {k: v for k, v in part[head].items() if k != tail}
    if isinstance(part.get("scenario"), dict):  # the registry's pointer to the class, not a parameter of the world
        part["scenario"] = {k: v for k, v in part["scenario"].items() if k != "target"}
    part.update(extra)
    return hashlib.sha256(json.dumps(part, sort_keys=True).encode()).hexdigest()[:16]


def read_state(ckpt: Path) -> dict:
    """The checkpoint's state (empty when there is none); UserError on an unreadable one."""
    path = ckpt / STATE
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise UserError(f"unreadable checkpoint {path}: {exc}; delete {ckpt.parent} to start over") from exc


def write_state(ckpt: Path, state: dict) -> None:
    """Write the state atomically: a kill leaves the old one or the new one, never half of one."""
    ckpt.mkdir(parents=True, exist_ok=True)
    tmp = ckpt / (STATE + ".tmp")
    tmp.write_text(json.dumps(state))
    tmp.replace(ckpt / STATE)


def check_same_config(state: dict, expected_hash: str, run_dir: Path) -> None:
    """Refuse to continue a run folder written with another config."""
    if state and state.get("config_hash") != expected_hash:
        raise UserError(f"{run_dir} holds a run with a different config; delete it or set another runs_dir")


def check_writable(folder: str | Path, what: str = "runs_dir") -> None:
    """Refuse, before any work, a folder that cannot be made or written (UserError); leave nothing behind."""
    import os
    import tempfile

    path = Path(folder)
    missing = []
    p = path
    while not p.exists():
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    if p.exists() and not p.is_dir():
        raise UserError(f"{what} {folder} cannot be used: {p} is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".gim-write-check-", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise UserError(f"{what} {folder} cannot be written: {exc.strerror or exc}") from exc
    finally:
        for d in missing:  # the folders made only for the check (deepest first)
            try:
                d.rmdir()
            except OSError:
                pass


def write_json_atomic(path: Path, data) -> None:
    """``data`` as JSON at ``path``, written atomically (a temporary file beside it, then a rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2))
    tmp.replace(path)


@contextmanager
def one_writer(folder: Path) -> Iterator[None]:
    """Hold the run folder's lock (``fcntl.flock`` on ``folder/.lock``) for as long as the run writes it.

    A second process on the same folder gets one line naming the holder's process id (UserError, exit 2),
    before it writes anything else.  The lock is the kernel's: it goes with the process that held it, so a
    lock file left by a killed run is taken over at once.
    """
    import fcntl

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    f = open(folder / ".lock", "a+")
    try:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "another process"
            raise UserError(
                f"{folder} is being written by process {holder}; wait for it to finish or stop it first"
            ) from None
        f.seek(0)
        f.truncate()
        f.write(str(os.getpid()))
        f.flush()
        yield
    finally:
        f.close()
