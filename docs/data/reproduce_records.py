"""Carry a long `make reproduce` across machines through git: its records, never its raw runs.

    python docs/data/reproduce_records.py pack RUNS DEST     # RUNS' records into DEST (merged, never overwritten)
    python docs/data/reproduce_records.py unpack DEST RUNS [--phase1]   # DEST's records into a fresh RUNS

A record is what the report and the resume read, and nothing else:
- phase 1: ``skills/<sampler>/seed<k>/metrics.json`` and ``cycles.csv``, the library's ``check.json`` and
  ``manifest.json``, ``library.sha256`` (the weights' hash, to tell whether phase 1 run again on another
  machine gave the same library), and ``checkpoint/state.json`` cut to its config hash (what makes phase 1
  skip the run: a GIME seed is packed only once every run that reads its library has finished);
- phase 2: ``morl/<scenario>/<group>/<method>/seed<k>/summary.json``, ``episodes.csv``, ``skill_choices.json``
  (GIM-MORL), ``config.yaml``, and ``checkpoint/state.json`` cut to its counters and ``config_hash`` (what makes
  the resume skip a finished run; the policies and replay buffers stay behind);
- ``times.csv``: each finished MLflow run's start and end (the core-hours), its commit and the machine it ran
  on.

A run is packed only once it has finished (its summary.json or metrics.json exists); an unfinished run is
redone from its start on the next machine, since its checkpoint (policies, replay buffers) stays behind.
"""

from __future__ import annotations

import csv
import hashlib
import json
import shutil
import socket
import sys
from pathlib import Path

PHASE1 = ("metrics.json", "cycles.csv", "library/check.json", "library/manifest.json")
PHASE2 = ("summary.json", "episodes.csv", "skill_choices.json", "config.yaml")
#: a finished run's checkpoint state, less its rows (in episodes.csv) and its checkpoint folder (not carried): what
#: the resume reads to skip a finished run
MARKER_KEYS = ("blocks_done", "protocol_episode", "bookkeeping_episodes", "mlflow_run_id", "config_hash")
MARKER = "checkpoint/state.json"
#: a finished phase-1 run's checkpoint state cut to what makes phase 1 skip it (its config hash, which holds the skill
#: rewards' version from `487ef82` on): a library whose runs are all packed is not trained again on the next machine
PHASE1_MARKER_KEYS = ("cycle_done", "config_hash", "mlflow_run_id")
TIMES = "times.csv"
FIELDS = ("run_id", "kind", "scenario", "group", "method", "sampler", "seed", "start_ms", "end_ms", "commit", "machine")


def _copy_new(src: Path, dst: Path) -> int:
    if dst.exists() or not src.is_file():
        return 0
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src, dst)
    return 1


def _machine() -> str:
    """This machine: its host name and CPU model (floating-point results can differ between CPUs)."""
    model = ""
    try:
        model = next(
            (line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), ""
        )
    except OSError:
        pass
    return f"{socket.gethostname()} ({model})" if model else socket.gethostname()


def _times(runs: Path) -> list[dict]:
    """Every FINISHED run in ``runs``' MLflow store (``mlflow.db``) with its own start and end, read from its
    name: ``skills-<sampler>-seed<k>`` or ``morl-<method>-<scenario>-<group>-seed<k>`` (sweeps' parent runs
    left out)."""
    import sqlite3

    db = runs / "mlflow.db"
    if not db.is_file():
        return []
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = con.execute(
        "SELECT r.run_uuid, r.name, r.start_time, r.end_time, t.value FROM runs r LEFT JOIN tags t "
        "ON t.run_uuid = r.run_uuid AND t.key = 'mlflow.source.git.commit' WHERE r.status = 'FINISHED'"
    ).fetchall()
    con.close()
    out, machine = [], _machine()
    for run_id, name, start, end, commit in rows:
        parts = str(name).split("-")
        if parts[0] == "skills" and len(parts) == 3:
            kind, sampler, scenario, group, method = "skills", parts[1], "", "", ""
        elif parts[0] == "morl" and len(parts) == 5:
            kind, sampler, (method, scenario, group) = "morl", "", parts[1:4]
        else:
            continue
        out.append(
            {
                "run_id": run_id,
                "kind": kind,
                "scenario": scenario,
                "group": group,
                "method": method,
                "sampler": sampler,
                "seed": parts[-1].removeprefix("seed"),
                "start_ms": start,
                "end_ms": end,
                "commit": commit or "",
                "machine": machine,
            }
        )
    return out


#: the phase-2 methods that read a seed's GIME library
READS_LIBRARY = ("gim_morl", "random_skills")


def library_runs_done(runs: Path, seed: str) -> bool:
    """Whether every phase-2 run that reads GIME library ``seed`` (GIM-MORL and the random-skills floor, every
    scenario and group) has finished in ``runs``."""
    done = [f.parent.parent.name for f in runs.glob(f"morl/*/*/*/{seed}/summary.json")]
    return all(done.count(m) == 6 for m in READS_LIBRARY)


def _library_digest(run: Path, dest: Path) -> None:
    """The SHA-256 of the library a run read from another run's folder (its config's ``skills``), beside its
    packed records, so that two machines' runs of one seed on different libraries cannot pass for one."""
    import yaml

    weights = Path(yaml.safe_load((run / "config.yaml").read_text())["skills"]) / "skills.safetensors"
    _write_digest(weights, dest, str(weights))


def _write_digest(weights: Path, dest: Path, name: str) -> None:
    """``dest``: ``sha256sum``'s line for ``weights``, under ``name``."""
    dest.write_text(f"{hashlib.sha256(weights.read_bytes()).hexdigest()}  {name}\n")


def pack(runs: str, dest: str) -> None:
    """``runs``' finished records into ``dest``.  A GIME library, and the runs that read it, are packed only
    once all of those runs have finished on this machine: otherwise the next machine trains that seed's library
    again (phase 1 differs between CPUs) and redoes its runs with it.  Runs that read another run's library
    (``docs/data/ts_long.sh``, ``sar_long.sh``: none under ``runs/skills``) are packed as they finish, with that
    library's SHA-256 (``library.sha256``)."""
    src, out = Path(runs), Path(dest)
    n1 = n2 = 0
    for f in sorted(src.glob("skills/*/seed*/metrics.json")):
        d = f.parent
        rel = d.relative_to(src)
        if d.parent.name == "gime" and not library_runs_done(src, d.name):
            continue
        n1 += sum(_copy_new(d / name, out / rel / name) for name in PHASE1)
        if (d / MARKER).is_file() and not (out / rel / MARKER).exists():  # what phase 1's skip reads
            state = json.loads((d / MARKER).read_text())
            marker = {k: state[k] for k in PHASE1_MARKER_KEYS if k in state}
            (out / rel / MARKER).parent.mkdir(parents=True, exist_ok=True)
            (out / rel / MARKER).write_text(json.dumps({**marker, "records_only": True}, indent=1) + "\n")
        weights = d / "library" / "skills.safetensors"
        if weights.is_file() and not (out / rel / "library.sha256").exists():
            _write_digest(weights, out / rel / "library.sha256", "library/skills.safetensors")
    for f in sorted(src.glob("morl/*/*/*/seed*/summary.json")):
        d = f.parent
        rel = d.relative_to(src)
        if (out / rel / "summary.json").exists():
            continue
        own = (src / "skills" / "gime" / d.name).is_dir()  # the library is this run's (not another run's, read)
        if d.parent.name in READS_LIBRARY and own and not library_runs_done(src, d.name):
            continue
        n2 += 1
        for name in PHASE2:
            _copy_new(d / name, out / rel / name)
        state = json.loads((d / MARKER).read_text())
        (out / rel / MARKER).parent.mkdir(parents=True, exist_ok=True)
        marker = {k: state[k] for k in MARKER_KEYS if k in state}
        (out / rel / MARKER).write_text(json.dumps({**marker, "records_only": True}, indent=1) + "\n")
        if d.parent.name in READS_LIBRARY and not own:
            _library_digest(d, out / rel / "library.sha256")
    table = out / TIMES
    have = {}
    if table.is_file():
        with table.open() as fh:
            have = {row["run_id"]: row for row in csv.DictReader(fh)}
    for row in _times(src):
        if row["kind"] == "skills":
            packed = out / "skills" / row["sampler"] / f"seed{row['seed']}" / "metrics.json"
        else:
            run = out / "morl" / row["scenario"] / row["group"] / row["method"] / f"seed{row['seed']}"
            packed = run / "summary.json"
        if packed.is_file():  # the times of the runs whose records are packed, and only theirs
            have.setdefault(row["run_id"], row)
    out.mkdir(parents=True, exist_ok=True)
    with table.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(sorted(have.values(), key=lambda r: int(r["start_ms"])))
    print(f"packed {n1} phase-1 files, {n2} new phase-2 runs; {len(have)} timed runs in {table}")


def unpack(dest: str, runs: str, phase1: bool = False) -> None:
    """The phase-2 records into ``runs`` (a resumed reproduce skips those runs); with ``phase1`` also phase 1's
    (for the report, once no phase-1 run is left to do: a present ``metrics.json`` makes phase 1 skip a run
    whose library is not here)."""
    src, out = Path(dest), Path(runs)
    n = 0
    for f in sorted(src.glob("morl/*/*/*/seed*/summary.json")):
        rel = f.parent.relative_to(src)
        n += sum(_copy_new(f.parent / name, out / rel / name) for name in (*PHASE2, MARKER))
    m = 0
    if phase1:
        for f in sorted(src.glob("skills/*/seed*/metrics.json")):
            rel = f.parent.relative_to(src)
            m += sum(_copy_new(f.parent / name, out / rel / name) for name in (*PHASE1, MARKER))
    print(f"unpacked {n} phase-2 and {m} phase-1 files into {out}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--phase1"]
    if len(args) != 3 or args[0] not in ("pack", "unpack"):
        sys.exit(__doc__)
    if args[0] == "pack":
        pack(args[1], args[2])
    else:
        unpack(args[1], args[2], phase1="--phase1" in sys.argv)
