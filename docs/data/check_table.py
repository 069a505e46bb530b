"""Phase 1's behaviour checks as one table: ``python docs/data/check_table.py RUNS OUT.csv [SAMPLER]``.

One row per seed and skill of ``RUNS/skills/SAMPLER/seed<k>/`` (default sampler: gime): whether the skill passed
``gim skills check`` (``library/check.json``), the check's medians, and the cycles the sampler gave the skill
(``metrics.json``'s exploration ratio times the cycles in ``cycles.csv``).  Prints the skills passed per seed.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

FIELDS = ("seed", "skill", "passed", "forward", "yaw", "rpm", "heading_change_deg", "nearest_gain", "cycles_practised")


def rows(runs: Path, sampler: str = "gime") -> list[dict]:
    out = []
    for d in sorted((runs / "skills" / sampler).glob("seed*"), key=lambda p: int(p.name[4:])):
        check = d / "library" / "check.json"
        if not check.is_file():
            continue
        c = json.loads(check.read_text())
        m = json.loads((d / "metrics.json").read_text())
        with (d / "cycles.csv").open() as fh:
            cycles = sum(1 for _ in csv.DictReader(fh))
        for skill, r in c.items():
            b = r["behaviour"]
            out.append(
                {
                    "seed": int(d.name[4:]),
                    "skill": skill,
                    "passed": bool(r["passed"]),
                    **{k: round(float(b[k]), 4) for k in FIELDS[3:8]},
                    "cycles_practised": round(m["exploration"][skill] * cycles),
                }
            )
    return out


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    table = rows(Path(sys.argv[1]), sys.argv[3] if len(sys.argv) == 4 else "gime")
    with open(sys.argv[2], "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(table)
    seeds = sorted({r["seed"] for r in table})
    passed = [sum(r["passed"] for r in table if r["seed"] == s) for s in seeds]
    print(f"skills passing per library (seeds {seeds}): {passed}; {sum(p >= 9 for p in passed)} pass at least 9")
