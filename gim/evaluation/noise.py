"""The test-noise study: how much the sum of median rewards moves when its test episodes are resampled.

For a finished run's test episodes (``episodes.csv``), ``k`` episodes are drawn per test preference (with
replacement: a bootstrap of a run with ``k`` test episodes per preference), the medians summed, ``draws``
times; the spread (standard deviation) of those sums is the noise a run's sum carries with ``k`` test episodes.
``python -m gim.evaluation.noise RUN_DIR... [--k 1,2,5,10,20]`` prints it per run and ``k`` as JSON.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd


def resampled_sums(test: pd.DataFrame, k: int, draws: int = 2000, seed: int = 0) -> np.ndarray:
    """Sums of median scalarised returns with ``k`` test episodes per preference drawn with replacement."""
    rng = np.random.default_rng(seed)
    blocks = [g.scalarised.to_numpy() for _, g in test.groupby("block")]
    total = np.zeros(draws)
    for r in blocks:
        picks = r[rng.integers(0, len(r), size=(draws, int(k)))]
        total += np.median(picks, axis=1)
    return total


def noise_table(run_dirs: list[Path], ks: list[int], draws: int = 2000) -> list[dict]:
    """One row per run and ``k``: the standard deviation and the 5-95 % range of the resampled sums."""
    rows = []
    for run in run_dirs:
        df = pd.read_csv(Path(run) / "episodes.csv")
        test = df[df.phase == "test"]
        n = int(test.groupby("block").size().min())
        for k in ks:
            sums = resampled_sums(test, k, draws)
            rows.append(
                {
                    "run": str(run),
                    "test_episodes_recorded": n,
                    "k": int(k),
                    "sd": float(sums.std()),
                    "p05": float(np.percentile(sums, 5)),
                    "p95": float(np.percentile(sums, 95)),
                }
            )
    return rows


def main(argv: list[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    ks = [1, 2, 5, 10, 20]
    if "--k" in args:
        i = args.index("--k")
        ks = [int(x) for x in args[i + 1].split(",")]
        del args[i : i + 2]
    print(json.dumps(noise_table([Path(a) for a in args], ks), indent=2))


if __name__ == "__main__":
    main()
