"""A one-node SLURM cluster for a test: this host as controller and node, started from a ``slurm.conf`` in a
temporary folder (Debian's ``slurmctld``, ``slurmd``, ``slurm-client`` and ``munge``; no accounting database).

:func:`start` returns the cluster or the reason it cannot start here (not root, a package missing, a daemon
that does not come up within seconds, a SLURM already running); :meth:`Cluster.stop` shuts the daemons it
started down and says whether they are gone.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

PACKAGES = "apt-get install --no-install-recommends slurmctld slurmd slurm-client munge"
CONF = """ClusterName=gim
SlurmctldHost={host}
AuthType=auth/munge
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={host} CPUs={cpus} RealMemory={memory} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""


@dataclass
class Cluster:
    root: Path
    conf: Path
    started_munge: bool
    pids: dict[str, int] = field(default_factory=dict)

    @property
    def env(self) -> dict[str, str]:
        return {**os.environ, "SLURM_CONF": str(self.conf)}

    def log(self) -> str:
        return "\n".join(
            (self.root / f"{d}.log").read_text()[-2000:]
            for d in ("slurmctld", "slurmd")
            if (self.root / f"{d}.log").is_file()
        )

    def stop(self) -> list[str]:
        """Shut the cluster down (``scontrol shutdown``, then munged if this started it); the daemons still
        alive after 10 s (empty: a clean shutdown)."""
        subprocess.run(["scontrol", "shutdown"], env=self.env, capture_output=True, timeout=30)
        if self.started_munge and "munged" in self.pids:
            _kill(self.pids["munged"])
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(p) for p in self.pids.values()):
            time.sleep(0.2)
        return [name for name, pid in self.pids.items() if _alive(pid)]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except OSError:
        return False
    try:  # a zombie (exited, not yet reaped by its parent) is gone for every purpose here
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _kill(pid: int) -> None:
    try:
        os.kill(pid, 15)
    except OSError:
        pass


def _pid(path: Path, timeout: float = 5.0) -> int | None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if path.is_file() and path.read_text().strip():
            return int(path.read_text().split()[0])
        time.sleep(0.1)
    return None


def start(root: Path, timeout: float = 20.0) -> Cluster | str:
    """Start the cluster under ``root``, or say why it cannot start here."""
    if os.geteuid() != 0:
        return "starting munged, slurmctld and slurmd needs root"
    missing = [b for b in ("munged", "slurmctld", "slurmd", "sinfo", "sbatch", "scontrol") if not _which(b)]
    if missing:
        return f"SLURM is not installed (no {', '.join(missing)}): {PACKAGES}"
    if subprocess.run(["pgrep", "-x", "slurmctld"], capture_output=True).returncode == 0:
        return "a slurmctld is running on this host already"
    for d in ("state", "spool"):
        (root / d).mkdir(parents=True, exist_ok=True)
    host = socket.gethostname().split(".")[0]
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2**20 // 2
    conf = root / "slurm.conf"
    conf.write_text(CONF.format(host=host, root=root, cpus=os.cpu_count() or 1, memory=memory))
    cluster = Cluster(root, conf, started_munge=False)
    munge_pid = Path("/run/munge/munged.pid")
    if subprocess.run(["pgrep", "-x", "munged"], capture_output=True).returncode != 0:
        Path("/run/munge").mkdir(parents=True, exist_ok=True)
        shutil.chown("/run/munge", "munge", "munge")
        out = subprocess.run(["munged", "--force"], capture_output=True, text=True, timeout=30)
        pid = _pid(munge_pid)
        if out.returncode != 0 or pid is None:
            return f"munged did not start: {out.stderr.strip()[-300:]}"
        cluster.started_munge, cluster.pids["munged"] = True, pid
    for daemon in ("slurmctld", "slurmd"):
        out = subprocess.run([daemon, "-f", str(conf)], capture_output=True, text=True, timeout=30)
        pid = _pid(root / f"{daemon}.pid")
        if out.returncode != 0 or pid is None:
            cluster.stop()
            return f"{daemon} did not start: {out.stderr.strip()[-300:]} {cluster.log()[-300:]}"
        cluster.pids[daemon] = pid
    deadline = time.time() + timeout
    while time.time() < deadline:
        state = subprocess.run(["sinfo", "-h", "-o", "%t"], env=cluster.env, capture_output=True, text=True)
        if state.stdout.strip() == "idle":
            return cluster
        time.sleep(0.5)
    cluster.stop()
    return f"the node did not come up within {timeout:.0f} s: {cluster.log()[-300:]}"


def _which(name: str) -> str | None:
    return shutil.which(name) or shutil.which(name, path="/usr/sbin:/sbin")
