"""Two tables of the report read from run folders: the behaviour check of every phase-1 library, and how often
GIM-MORL chose each skill in training and in testing.  Pure functions over the folders' JSON files."""

from __future__ import annotations

import json
from pathlib import Path

from gim.skills.rewards import SKILL_NAMES


def check_table(runs: Path | None) -> list[str]:
    """Per sampler: for each skill, on how many libraries it passes the behaviour check; and per library, how
    many skills pass (``runs/skills/<sampler>/seed<N>/library/check.json``)."""
    if runs is None:
        return []
    found: dict[str, dict[int, dict]] = {}
    for f in sorted(Path(runs).glob("skills/*/seed*/library/check.json")):
        try:
            found.setdefault(f.parts[-4], {})[int(f.parts[-3][4:])] = json.loads(f.read_text())
        except (ValueError, OSError):
            continue
    if not found:
        return ["No library carries a behaviour check (`gim skills check`).", ""]
    md = [
        'Behaviour check (`gim skills check`: 12 seeded start poses, 20 steps each; README, "The skills"): on '
        "how many libraries each skill passes.",
        "",
        "| skill | " + " | ".join(found) + " |",
        "| --- | " + " | ".join("---" for _ in found) + " |",
    ]
    for skill in SKILL_NAMES:
        cells = []
        for libs in found.values():
            have = [c for c in libs.values() if skill in c]
            cells.append(f"{sum(c[skill]['passed'] for c in have)} of {len(have)}")
        md.append(f"| {skill} | " + " | ".join(cells) + " |")
    for sampler, libs in found.items():
        per = [sum(r["passed"] for r in c.values()) for _, c in sorted(libs.items())]
        at_least_9 = sum(p >= 9 for p in per)
        md.append("")
        md.append(
            f"{sampler}: skills passing per library (seeds {', '.join(map(str, sorted(libs)))}): "
            f"{', '.join(map(str, per))}; {at_least_9} of {len(per)} libraries pass at least 9 of 10."
        )
    return md + [""]


def choice_table(runs: Path | None, label) -> list[str]:
    """Per scenario and group: the share of GIM-MORL's decisions that chose each skill, in training and in
    testing, over its seeds (``skill_choices.json``)."""
    if runs is None:
        return []
    cells: dict[tuple[str, str], dict[str, dict[str, int]]] = {}
    lines: dict[tuple[str, str], list[str]] = {}
    for f in sorted(Path(runs).glob("morl/*/*/*/seed*/skill_choices.json")):
        scen, group, method = f.parts[-5], f.parts[-4], f.parts[-3]
        try:
            data = json.loads(f.read_text())
        except (ValueError, OSError):
            continue
        key = (f"{scen}/{group}", method)
        acc = cells.setdefault(key, {"train": {}, "test": {}})
        for phase in ("train", "test"):
            for skill, n in data.get(phase, {}).items():
                acc[phase][skill] = acc[phase].get(skill, 0) + int(n)
        lines.setdefault(key, data.get("line", []))
    if not cells:
        return []
    md = [
        "Skill choices of the methods that choose skills: the share of decisions per skill (train / test), over "
        "seeds, and the skill line (the first seed's; `method.skill_order`).",
        "",
        "| scenario / group | method | " + " | ".join(SKILL_NAMES) + " | line |",
        "| --- | --- | " + " | ".join("---" for _ in SKILL_NAMES) + " | --- |",
    ]
    for (where, method), acc in sorted(cells.items()):
        tot = {p: max(sum(acc[p].values()), 1) for p in acc}
        row = [
            f"{100 * acc['train'].get(s, 0) / tot['train']:.0f} / {100 * acc['test'].get(s, 0) / tot['test']:.0f}"
            for s in SKILL_NAMES
        ]
        line = ", ".join(lines[(where, method)])
        md.append(f"| {where} | {label[method]} | " + " | ".join(row) + f" | {line} |")
    return md + [""]
