"""`gim lifelong run`: phase 2 switches itself on after the scenario's objects appear, and never before."""

import json

import pytest

from gim.config import compose
from gim.errors import UserError


def test_a_smoke_lifelong_run_starts_phase_2_after_the_objects_appear_and_never_before(tmp_path, monkeypatch):
    from gim.lifelong import lifelong_run

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    overrides = ["budget=smoke", "scenario=ts", f"runs_dir={tmp_path}", "lifelong.appear_episode=22"]
    r = lifelong_run(compose(overrides), overrides, progress=False)
    # smoke: 11 episodes per cycle (1 practice + 10 evaluation), so the objects appear at episode 22 exactly
    assert r["appear_episode"] == 22 and not r["premature"]
    assert 22 <= r["alarm_episode"] < r["phase1_episodes"] and r["delay"] == r["alarm_episode"] - 22
    assert r["alarm_stream"] == "obs:objects_in_view"  # nothing was in view before: the detector's only stream
    run = tmp_path / "lifelong" / "ts" / "seed0"
    assert json.loads((run / "lifelong.json").read_text()) == r
    assert lifelong_run(compose(overrides), overrides, progress=False) == r  # done: read back, nothing rerun
    with pytest.raises(UserError, match="holds a run with a different config"):
        changed = [*overrides, "lifelong.drift.ph_threshold=5.0"]
        lifelong_run(compose(changed), changed, progress=False)
    summary = json.loads(
        (run / "phase2" / "morl" / "ts" / "stationary" / "gim_morl" / "seed0" / "summary.json").read_text()
    )
    assert summary["method"] == "gim_morl" and len(summary["median_scalarised"]) == 10
    assert (run / "phase1" / "skills" / "gime" / "seed0" / "library" / "manifest.json").is_file()
    assert r["library"].endswith("library") and summary["sum_of_median_rewards"] == r["phase2"]["sum_of_median_rewards"]


@pytest.mark.parametrize(
    "override, message",
    [
        ("scenario=arena", "gim lifelong run needs a scenario with objects"),
        ("lifelong.drift.detector=none", "lifelong.drift.detector=none would never start phase 2"),
        ("lifelong.max_episodes=5", "lifelong.max_episodes (5) must exceed lifelong.appear_episode (60) >= 0"),
    ],
)
def test_a_lifelong_run_that_could_never_start_phase_2_is_refused_before_any_work(tmp_path, override, message):
    from gim.lifelong import lifelong_run

    with pytest.raises(UserError, match=message.replace("(", r"\(").replace(")", r"\)")):
        lifelong_run(compose(["budget=smoke", f"runs_dir={tmp_path}", override]), progress=False)
    assert not (tmp_path / "lifelong").exists()
