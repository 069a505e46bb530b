"""The report's clips: per scenario, GIM-MORL's seed-0 run at its first test preference, as a small GIF.

The run folder must have kept its policies (``coverage_set/`` and
``config.yaml``, written at the end of ``gim morl run``; records downloaded
from MLflow hold neither); otherwise the report says so in a line.  The
stationary group's run is shown when there is one, else the non-stationary.
Each GIF is at most 40 frames of 240 x 240 pixels (a frame every few steps), 8 per second.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from gim.evaluation.claims import OURS
from gim.evaluation.records import scenario_label

CLIP_FRAMES = 40
CLIP_INCHES, CLIP_DPI = 3.0, 80  # 240 x 240 pixels, as `gim morl show` draws them
CLIP_FPS = 8


def _run_folder(runs: Path, scenario: str) -> Path | None:
    for group in ("stationary", "nonstationary"):
        folder = runs / "morl" / scenario / group / OURS / "seed0"
        if (folder / "summary.json").is_file():
            return folder
    return None


def scenario_clips(runs: Path | None, scenarios: list[str]) -> tuple[list[str], dict[str, bytes]]:
    """Markdown lines and ``{figure name: GIF bytes}`` for ``scenarios`` (in that order)."""
    import numpy as np

    from gim.envs.video import named_return
    from gim.errors import UserError
    from gim.morl.playback import load_run, show_run

    if runs is None or not scenarios:
        return [], {}
    md = [
        "### GIM-MORL at work",
        "",
        "One test episode per scenario of seed 0's coverage-set member serving the first test preference "
        "(deterministic, from the start of that preference's test block; `gim morl show` makes more): the trail, "
        "the skill at each decision, the vector return in the corner.",
        "",
    ]
    clips: dict[str, bytes] = {}
    for scen in scenarios:
        tag = scenario_label(scen)
        folder = _run_folder(Path(runs), scen)
        if folder is None:
            md += [f"- {tag}: no GIM-MORL run of seed 0 here.", ""]
            continue
        if not (folder / "coverage_set" / "policies.safetensors").is_file() or not (folder / "config.yaml").is_file():
            md += [f"- {tag}: no clip; {folder} kept no policies (coverage_set/, config.yaml).", ""]
            continue
        try:
            run = load_run(folder)
            pref = np.asarray(run.test_preferences[0], dtype=np.float64)
            with tempfile.TemporaryDirectory(prefix="gim-clip-") as tmp:
                shown = show_run(
                    run,
                    pref,
                    Path(tmp) / "clip.gif",
                    fps=CLIP_FPS,
                    max_frames=CLIP_FRAMES,
                    inches=CLIP_INCHES,
                    dpi=CLIP_DPI,
                )
                data = shown.video.read_bytes()
        except (UserError, OSError, ValueError, KeyError, RuntimeError) as exc:  # a clip is an extra
            md += [f"- {tag}: no clip; {exc}", ""]
            continue
        name = f"clip_{scen}"
        clips[name] = data
        w = ", ".join(f"{v:.2f}" for v in pref)
        ret = ", ".join(f"{n} {v:+.1f}" for n, v in named_return(shown.vector_return, shown.objectives))
        skills = f"; skills {' '.join(dict.fromkeys(shown.skills))}" if shown.skills else ""
        md += [
            f"- {tag} ({folder.parent.parent.name}), P=({w}), member {shown.member}: "
            f"{shown.steps} steps, return ({ret}){skills}",
            "",
            f"![GIM-MORL on {tag}](figures/{name}.gif)",
            "",
        ]
    return md, clips


__all__ = ["scenario_clips"]
