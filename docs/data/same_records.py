"""Do two runs folders hold the same phase-2 records?  For every run folder of B (``morl/<scenario>/<group>/
<method>/seed<k>``) with a finished ``summary.json``, compares its ``episodes.csv`` byte for byte with A's, and its
summary's results (the medians, the mean vector returns, the sum of medians; not its MLflow id).

    python docs/data/same_records.py docs/data/reproduce-e11bef7 runs/reproduce-d4b6944 [METHOD ...]

Prints one line per (method, scenario, group) and a total; exits 1 when any compared run differs (a run without
``episodes.csv`` counts as different; one that A lacks is counted as missing, not as a difference), 2 when there
is nothing to compare.  The records of
one commit's run are packed under docs/data/reproduce-C (``reproduce_records.py``), so A may be a packed folder.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

RESULTS = ("median_scalarised", "mean_vector_returns", "sum_of_median_rewards", "test_preferences")


def compare(a: Path, b: Path, methods: set[str] | None = None) -> dict[tuple[str, str, str], dict[str, list]]:
    """(method, scenario, group) -> {"same": [seed dirs], "different": [...], "missing": [...]} over B's finished
    runs (``missing``: A has no finished run there)."""
    out: dict[tuple[str, str, str], dict[str, list]] = defaultdict(lambda: {"same": [], "different": [], "missing": []})
    for summary in sorted(b.glob("morl/*/*/*/seed*/summary.json")):
        run = summary.parent
        scenario, group, method = run.parts[-4:-1]
        if methods and method not in methods:
            continue
        key, other = (method, scenario, group), a / run.relative_to(b)
        if not (other / "summary.json").is_file():
            out[key]["missing"].append(run.name)
            continue
        sa, sb = (json.loads((d / "summary.json").read_text()) for d in (other, run))
        episodes = [d / "episodes.csv" for d in (other, run)]
        same = all(e.is_file() for e in episodes) and episodes[0].read_bytes() == episodes[1].read_bytes()
        same = same and all(sa.get(k) == sb.get(k) for k in RESULTS)  # a run without episodes.csv: different
        out[key]["same" if same else "different"].append(run.name)
    return dict(out)


def main(argv: list[str]) -> int:
    usage = next(line.strip() for line in __doc__.splitlines() if line.strip().startswith("python "))
    if len(argv) < 2:
        print(f"usage: {usage}", file=sys.stderr)
        return 2
    a, b = Path(argv[0]), Path(argv[1])
    for folder in (a, b):
        if not (folder / "morl").is_dir():
            print(f"no phase-2 records under {folder} (no morl/ folder)", file=sys.stderr)
            return 2
    found = compare(a, b, set(argv[2:]) or None)
    if not found:
        print(f"no finished run of {' '.join(argv[2:]) or 'any method'} under {b}", file=sys.stderr)
        return 2
    totals = {"same": 0, "different": 0, "missing": 0}
    for (method, scenario, group), r in sorted(found.items()):
        line = ", ".join(f"{len(r[k])} {k}" for k in totals if r[k])
        if r["different"]:
            line += f" ({' '.join(r['different'])})"
        print(f"{method} {scenario} {group}: {line}")
        for k in totals:
            totals[k] += len(r[k])
    print("total: " + ", ".join(f"{v} {k}" for k, v in totals.items()))
    return 1 if totals["different"] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
