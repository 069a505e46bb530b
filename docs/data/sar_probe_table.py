"""GIM-MORL on SAR stationary under the probes' variants (docs/data/sar_probe.sh), beside the rules' own runs.

    python docs/data/sar_probe_table.py FLOORS VARIANT_DIR [VARIANT_DIR ...]

FLOORS: a records folder with the floors' runs of the same budget (random actions, random skills: they do not
learn, so the test rule does not change their episodes); each VARIANT_DIR: a records folder with GIM-MORL's runs
(``morl/sar/stationary/gim_morl/seed<k>``).  Prints per folder: the mean sum of median rewards, the seeds ahead of
each floor, the report's floor check (``gim.evaluation.verdicts.learned``: Holm p over the two floors), the mean
test returns per objective (victim +3 each, fire -5 an entry) and the share of test episodes that enter fire or
find a victim.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

from gim.evaluation.records import load_records, morl_frame, per_seed
from gim.evaluation.verdicts import learned


def sums(folder: Path, method: str) -> dict[int, float]:
    """Per seed, a method's sum of median rewards on SAR stationary, read as the report reads the records."""
    return per_seed(morl_frame(load_records(folder)), method, "sar", "stationary", "sum_median")


def test_shares(folder: Path, method: str = "gim_morl") -> tuple[np.ndarray, float, float]:
    """Mean test return per objective over runs and episodes, and the shares of test episodes with a fire entry
    and with a victim found."""
    rows = [
        r
        for f in sorted((folder / "morl/sar/stationary" / method).glob("seed*/episodes.csv"))
        for r in csv.DictReader(f.open())
        if r["phase"] == "test"
    ]
    v = np.array([[float(r["return1"]), float(r["return2"])] for r in rows])
    return v.mean(axis=0), float((v[:, 1] < 0).mean()), float((v[:, 0] > 0).mean())


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    floors_dir = Path(argv[0])
    floors = {f: sums(floors_dir, f) for f in ("random_actions", "random_skills")}
    for f, v in floors.items():
        mean, fire, victim = test_shares(floors_dir, f)
        print(
            f"floor {f}: {np.mean(list(v.values())):.2f}; victim {mean[0]:.2f}, fire {mean[1]:.2f}, "
            f"fire eps {fire:.3f}, victim eps {victim:.3f}"
        )
    print("folder | GIM-MORL | ahead of random actions / skills | learned | victim | fire | fire eps | victim eps")
    for arg in argv[1:]:
        folder = Path(arg)
        ours = sums(folder, "gim_morl")
        if len(ours) != 10:
            print(f"{folder}: {len(ours)} GIM-MORL runs, not 10", file=sys.stderr)
            return 2
        ok, why = learned(ours, floors)
        ahead = " / ".join(str(sum(ours[s] > fl[s] for s in ours)) for fl in floors.values())
        mean, fire, victim = test_shares(folder)
        print(
            f"{folder.name} | {np.mean(list(ours.values())):.2f} | {ahead} | {ok} ({why}) | {mean[0]:.2f} | "
            f"{mean[1]:.2f} | {fire:.3f} | {victim:.3f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
