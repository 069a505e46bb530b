"""GIM-MORL acting by its critic (``method.acting=critic``) beside the rules' runs, on a scenario's stationary group.

    python docs/data/acting_table.py SCENARIO RULES VARIANT [GROUP]

RULES: the one-commit run's records folder (the floors, the oracle, IM-MORL, OLS, TLO and GIM-MORL acting by its
actor, on the same libraries, seeds and worlds); VARIANT: a records folder with GIM-MORL's runs under the variant
(``docs/data/sar_probe.sh C method.acting=critic`` with ``SCENARIO`` and ``LIBS``, or a one-commit run's records
at that default); GROUP: ``stationary`` (the default) or ``nonstationary``.  Prints per GIM-MORL: the mean
sum of median rewards, the seeds ahead of each floor, the report's floor check (Holm p over the two floors), the
normalised score against the oracle, the actor's agreement with its critic where logged; then the variant against
the rules' GIM-MORL (paired, exact signed-rank p, Hodges-Lehmann, A12) and against each other learner (one Holm
family, as the report's comparisons).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from gim.evaluation.records import load_records, morl_frame, per_seed
from gim.evaluation.verdicts import learned
from gim.metrics import normalised_score
from gim.stats import comparison_table, paired_wilcoxon

FLOORS = ("random_actions", "random_skills")
LEARNERS = ("im_morl", "ols", "tlo")


def sums(frame, method: str, scenario: str, group: str) -> dict[int, float]:
    """Per seed, a method's sum of median rewards on the scenario's group, as the report reads it."""
    return per_seed(frame, method, scenario, group, "sum_median")


def follows(folder: Path, scenario: str, group: str) -> list[float]:
    """The logged share of replay states where HDDPG's actor picks its critic's best skill, per run."""
    out = []
    for f in sorted((folder / "morl" / scenario / group / "gim_morl").glob("seed*/summary.json")):
        v = json.loads(f.read_text()).get("method_metrics", {}).get("hddpg_actor_follows_critic")
        if v is not None:
            out.append(float(v))
    return out


def main(argv: list[str]) -> int:
    if len(argv) not in (3, 4) or argv[3:] not in ([], ["stationary"], ["nonstationary"]):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    scenario, rules_dir, variant_dir = argv[0], Path(argv[1]), Path(argv[2])
    group = argv[3] if len(argv) == 4 else "stationary"
    rules, variant = morl_frame(load_records(rules_dir)), morl_frame(load_records(variant_dir))
    floors = {f: sums(rules, f, scenario, group) for f in FLOORS}
    oracle = sums(rules, "oracle", scenario, group)
    best_floor = max(np.mean(list(v.values())) for v in floors.values())
    ceiling = np.mean(list(oracle.values()))
    for f, v in floors.items():
        print(f"floor {f}: {np.mean(list(v.values())):.2f}")
    print(f"oracle: {ceiling:.2f}")
    arms = {
        "actor (the rules)": (sums(rules, "gim_morl", scenario, group), []),
        "critic": (sums(variant, "gim_morl", scenario, group), follows(variant_dir, scenario, group)),
    }
    print(
        "GIM-MORL acting by | mean | ahead of random actions / skills | floor check | normalised | actor follows critic"
    )
    for name, (ours, agree) in arms.items():
        if len(ours) != 10:
            print(f"{name}: {len(ours)} GIM-MORL runs, not 10", file=sys.stderr)
            return 2
        ok, why = learned(ours, floors)
        ahead = " / ".join(str(sum(ours[s] > fl[s] for s in ours)) for fl in floors.values())
        mean = float(np.mean(list(ours.values())))
        share = f"{np.mean(agree):.2f} ({min(agree):.2f}-{max(agree):.2f})" if agree else "not logged"
        score = normalised_score(mean, best_floor, ceiling)
        print(f"{name} | {mean:.2f} | {ahead} | {ok} ({why}) | {score:.2f} | {share}")
    critic, actor = arms["critic"][0], arms["actor (the rules)"][0]
    r = paired_wilcoxon(critic, actor)
    print(
        f"critic vs actor: {r['wins']} wins, {r['losses']} losses; p {r['p']:.3f} (attainable {r['min_p']:.3f}), "
        f"HL {r['hl']:.2f} [{r['hl_low']:.2f}, {r['hl_high']:.2f}], A12 {r['a12']:.2f}"
    )
    for label, ours in (("actor", actor), ("critic", critic)):
        rows = comparison_table(ours, {m: sums(rules, m, scenario, group) for m in LEARNERS})
        text = "; ".join(
            f"{x['method']} {x['mean_theirs']:.2f}: Holm p {x['p_holm']:.3f}, HL {x['hl']:.2f}, A12 {x['a12']:.2f}"
            for x in rows
        )
        print(f"GIM-MORL ({label}) vs {text}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
