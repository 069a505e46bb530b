"""The one-commit run's price from its runs' own times (``times.csv``), with the cores' sharing counted.

A run's wall time is its core time only when no more processes than cores were busy.  This machine also ran
other work beside the reproduce (CAPQL's runs, which ``times.csv`` records, and test suites, which it does
not), so each run is charged, over each stretch of its life, ``min(1, cores / busy)``, where ``busy`` counts
the runs in ``times.csv`` alive then plus the ``--beside`` intervals (other single-process work).

    python docs/data/core_time.py docs/data/reproduce-e11bef7/times.csv [--cores 2]
        [--beside 2026-12-20T01:06:30Z/2026-12-20T01:50:00Z ...] [--beside-runs runs/drift-8b2b7fb/startview ...]
        [--paused capql:2026-12-20T00:06:44Z/2026-12-20T01:03:04Z ...] [--records docs/data/reproduce-e11bef7]
        [--log docs/data/reproduce-d4b6944/times-log.txt]

``--records`` (the packed records' folder) splits each learner run's core time between its training and its
test phase in proportion to their control steps (``summary.json``; one gradient step per control step in
both) and prints what the runs would cost with no training at all: phase 1, the floors, the ceiling and the
learners' test phases: an estimate of the price of any budget with the same seeds, phase 1 and test phase.

``--beside-runs`` adds the finished runs of other runs folders (their ``mlflow.db``) as such intervals.
"""

from __future__ import annotations

import argparse
import json
from datetime import datetime
from pathlib import Path

import pandas as pd
from reproduce_records import _times


def shared_core_seconds(
    runs: list[tuple[float, float]],
    beside: list[tuple[float, float]],
    cores: int,
    paused: list[tuple[set[int], float, float]] = (),
) -> list[float]:
    """Each run's core seconds: over every stretch of its life, ``min(1, cores / busy)`` per second.

    ``runs`` and ``beside`` are (start, end) pairs in seconds; ``busy`` counts the runs and the ``beside``
    intervals alive in that stretch.  ``paused`` are (run indices, start, end): those runs were stopped then (a
    run interrupted and resumed keeps its first start in MLflow), so they are neither charged nor busy.
    Returns one value per run, in ``runs``' order.
    """
    edges = sorted({t for a, b in [*runs, *beside] for t in (a, b)} | {t for _, a, b in paused for t in (a, b)})
    charged = [0.0] * len(runs)
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        stopped = set().union(*[who for who, a, b in paused if a <= lo and b >= hi])
        alive = [i for i, (a, b) in enumerate(runs) if a <= lo and b >= hi and i not in stopped]
        busy = len(alive) + sum(1 for a, b in beside if a <= lo and b >= hi)
        for i in alive:
            charged[i] += (hi - lo) * min(1.0, cores / busy)
    return charged


def log_intervals(text: str) -> tuple[list[tuple[float, float]], list[tuple[str, float, float]]]:
    """The work beside the run and the stops that a run's ``times.txt`` logs: (beside intervals, (who, start,
    end) pauses), times in seconds.

    Lines: ``beside START/END label`` and ``paused START/END who: label`` (one interval each), or
    ``beside-start TIME label`` ... ``beside-end TIME`` and ``paused-start TIME who: label`` ... ``paused-end TIME``
    (a ``beside-end`` closes the earliest open start whose label begins with its own, a ``paused-end`` the earliest
    open pause of its ``who``; an end with none open is an error).  A beside interval whose label starts with
    ``make test`` or ``pytest`` counts twice: the suite's two pytest-xdist workers, as they ran here.  Other lines
    (the jobs' own) are ignored.
    """
    beside, paused, open_beside, open_paused = [], [], [], []

    def times(word: str) -> tuple[float, float]:
        a, b = word.split("/")
        return _seconds(a), _seconds(b)

    def processes(label: str) -> int:
        return 2 if label.startswith(("make test", "pytest")) else 1

    for line in text.splitlines():
        kind, _, rest = line.partition(" ")
        stamp, _, label = rest.partition(" ")
        if kind == "beside":
            beside += [times(stamp)] * processes(label)
        elif kind == "paused":
            paused.append((label.partition(":")[0], *times(stamp)))
        elif kind == "beside-start":
            open_beside.append((label, _seconds(stamp)))
        elif kind == "beside-end":
            match = next((k for k, (lab, _) in enumerate(open_beside) if lab.startswith(label)), None)
            if match is None:
                raise ValueError(f"{line!r} ends no open beside interval")
            lab, start = open_beside.pop(match)
            beside += [(start, _seconds(stamp))] * processes(lab)
        elif kind == "paused-start":
            open_paused.append((label.partition(":")[0], _seconds(stamp)))
        elif kind == "paused-end":
            who = label.partition(":")[0]
            match = next((k for k, (w, _) in enumerate(open_paused) if w == who), None)
            if match is None:
                raise ValueError(f"{line!r} ends no open pause of {who!r}")
            who, start = open_paused.pop(match)
            paused.append((who, start, _seconds(stamp)))
    return beside, paused


def share_in_testing(train_steps: float, test_steps: float) -> float:
    """The share of a run's time that its test phase took, by control steps (every step of a learner updates)."""
    total = train_steps + test_steps
    return test_steps / total if total else 1.0


def _steps(records: Path, row) -> tuple[float, float]:
    """(training, test) control steps of one phase-2 run: its own count, ``control_steps_used`` in its packed
    ``summary.json`` (the sums of ``episodes.csv``'s lengths by phase)."""
    path = records / "morl" / row.scenario / row.group / row.method / f"seed{int(row.seed)}" / "summary.json"
    used = json.loads(path.read_text())["control_steps_used"]
    return float(used.get("train", 0)), float(used.get("test", 0))


def _seconds(stamp: str) -> float:
    return datetime.fromisoformat(stamp.replace("Z", "+00:00")).timestamp()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("times")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--beside", nargs="*", default=[], help="START/END in ISO time, one per other process")
    parser.add_argument("--beside-runs", nargs="*", default=[], help="other runs folders whose runs shared the cores")
    parser.add_argument("--paused", nargs="*", default=[], help="METHOD:START/END (METHOD or all): runs stopped then")
    parser.add_argument("--records", help="the packed records: split the learners' time into training and test")
    parser.add_argument("--log", help="the run's times.txt: its beside and paused intervals (log_intervals)")
    args = parser.parse_args()
    t = pd.read_csv(args.times)
    runs = list(zip(t.start_ms / 1000, t.end_ms / 1000, strict=True))
    beside = [tuple(_seconds(s) for s in pair.split("/")) for pair in args.beside]
    for folder in args.beside_runs:
        beside += [(r["start_ms"] / 1000, r["end_ms"] / 1000) for r in _times(Path(folder))]
    stops = []
    for item in args.paused:
        method, _, span = item.partition(":")
        stops.append((method, *(_seconds(s) for s in span.split("/"))))
    if args.log:
        logged_beside, logged_stops = log_intervals(Path(args.log).read_text())
        beside += logged_beside
        stops += logged_stops
    methods = t.method.fillna("")
    paused = [({i for i, m in enumerate(methods) if who in ("all", m)}, a, b) for who, a, b in stops]
    t["wall_min"] = (t.end_ms - t.start_ms) / 60000
    t["core_min"] = [s / 60 for s in shared_core_seconds(runs, beside, args.cores, paused)]
    t["method"] = t.method.fillna("phase 1 (" + t.sampler.fillna("") + ")")
    by = t.groupby(["method", t.scenario.fillna("")])[["wall_min", "core_min"]].agg(["count", "sum"])
    print(by.round(1).to_string())
    paper = t[t.method != "capql"]
    print(f"\nruns: {len(paper)} (CAPQL's {len(t) - len(paper)} apart)")
    print(
        f"wall time summed over runs: {paper.wall_min.sum() / 60:.2f} h; core-hours, sharing counted: "
        f"{paper.core_min.sum() / 60:.2f}"
    )
    if args.records:
        morl = paper[paper.kind == "morl"].copy()
        steps = [_steps(Path(args.records), r) for r in morl.itertuples()]
        morl["test_core_min"] = [c * share_in_testing(a, b) for c, (a, b) in zip(morl.core_min, steps, strict=True)]
        per = morl.groupby(["method", "scenario"])[["core_min", "test_core_min"]].mean()
        print("\nmean core-minutes per run, and its test phase's share:")
        print(per.round(2).to_string())
        no_training = paper[paper.kind != "morl"].core_min.sum() + morl.test_core_min.sum()
        print(
            f"these {len(paper)} runs with no training at all (phase 1, floors, ceiling, the learners' test "
            f"phases): {no_training / 60:.2f} core-hours"
        )


if __name__ == "__main__":
    main()
