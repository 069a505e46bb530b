"""The per-seed markdown table of docs/results.md from a per-seed CSV (docs/data/make_tables.py's output):
`python docs/data/seed_table.py CSV SCENARIO GROUP`."""

import sys

import pandas as pd

ORDER = ["gim_morl", "im_morl", "ols", "tlo", "random_skills", "random_actions", "oracle"]
LABEL = {
    "gim_morl": "GIM-MORL",
    "im_morl": "IM-MORL",
    "ols": "OLS",
    "tlo": "TLO",
    "random_skills": "random skills (floor)",
    "random_actions": "random actions (floor)",
    "oracle": "oracle (ceiling)",
}


def main(csv: str, scenario: str, group: str) -> None:
    df = pd.read_csv(csv)
    df = df[(df.scenario == scenario) & (df.group == group)]
    seeds = sorted(df.seed.unique())
    wide = df.pivot_table(index="method", columns="seed", values="sum_of_median_rewards")
    floors = [f for f in ("random_skills", "random_actions") if f in wide.index]
    print(
        "| method | "
        + " | ".join(f"s{s}" for s in seeds)
        + " | mean | "
        + " | ".join(f"ahead of {LABEL[f].split(' (')[0]}" for f in floors)
        + " |"
    )
    print("|---|" + "---|" * (len(seeds) + 1 + len(floors)))
    for m in [m for m in ORDER if m in wide.index]:
        row = wide.loc[m]
        ahead = [
            f"{int((row > wide.loc[f]).sum())} of {int(row.notna().sum())}" if m not in floors + ["oracle"] else ""
            for f in floors
        ]
        print(
            f"| {LABEL[m]} | "
            + " | ".join(f"{row.get(s, float('nan')):.1f}" for s in seeds)
            + f" | {row.mean():.1f} | "
            + " | ".join(ahead)
            + " |"
        )


if __name__ == "__main__":
    main(*sys.argv[1:4])
