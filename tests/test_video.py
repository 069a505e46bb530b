"""Watching what was learned: clips from a real env, real smoke skills and a real smoke GIM-MORL run."""

import re
import sys

import imageio.v3 as iio
import numpy as np
import pandas as pd
import pytest

from gim.envs.video import frames_expected
from gim.skills.rewards import SKILL_NAMES

from conftest import run_cli

FRAME = (240, 240, 3)  # 3 inches at 80 dpi


def frames_of(path):
    """Every frame of a clip, read back with imageio (its ffmpeg plugin for MP4, Pillow for GIF)."""
    plugin = {"plugin": "FFMPEG"} if path.suffix == ".mp4" else {}
    return iio.imread(path, index=None, **plugin)


def no_partial_files(folder):
    return not [p.name for p in folder.iterdir() if ".partial" in p.name]


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """A smoke GIME library (one cycle) and a smoke GIM-MORL run on TS with it, shared by the tests here."""
    from gim import cli

    root = tmp_path_factory.mktemp("video")
    lib = root / "skills" / "gime" / "seed0" / "library"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{root}/mlflow.db")
        for argv in (
            ["skills", "train", "budget=smoke", "seed=0", "skill_learning.cycles=1", "skill_learning.last_cycles=1"],
            ["morl", "run", "budget=smoke", "scenario=ts", "method=gim_morl", "seed=0", f"skills={lib}"],
        ):
            mp.setattr(sys, "argv", ["gim", *argv, f"runs_dir={root}"])
            cli.main()
    return root, lib, root / "morl" / "ts" / "stationary" / "gim_morl" / "seed0"


def test_envs_show_writes_a_clip_of_a_whole_episode_with_the_expected_frames(monkeypatch, capsys, tmp_path):
    video = tmp_path / "clips" / "ts.mp4"
    code, out, err = run_cli(
        monkeypatch, capsys, "envs", "show", "scenario=ts", "seed=1", "env.sim.episode_steps=20", "--video", str(video)
    )
    assert code == 0, err
    steps = int(re.search(r"(\d+) steps", out).group(1))
    assert steps == 20  # random actions reach no treasure: the episode ends at its time limit
    frames = frames_of(video)
    assert frames.shape == (frames_expected(20, 2), *FRAME) == (11, *FRAME)
    assert not (tmp_path / "runs").exists() and no_partial_files(video.parent)  # --video alone writes no pictures
    assert frames[0].std() > 0 and not np.array_equal(frames[0], frames[-1])  # the robot moved


def test_envs_show_gif_with_given_actions_ends_on_the_last_state(monkeypatch, capsys, tmp_path):
    video = tmp_path / "rg.gif"
    args = ["scenario=rg", "--video", str(video), "--actions", "1,1,1,1", "--steps", "9", "--every", "4"]
    code, out, err = run_cli(monkeypatch, capsys, "envs", "show", *args)
    assert code == 0, err
    assert frames_expected(9, 4) == 4  # steps 0, 4, 8 and the last one, 9
    assert frames_of(video).shape == (4, *FRAME)
    assert iio.improps(video).shape == (4, *FRAME)


def test_a_clip_takes_the_frame_size_asked_for(monkeypatch, capsys, tmp_path):
    video = tmp_path / "ts.gif"
    args = ["scenario=ts", "--video", str(video), "--steps", "4", "--every", "2", "--size", "320"]
    code, _, err = run_cli(monkeypatch, capsys, "envs", "show", *args)
    assert code == 0, err
    assert frames_of(video).shape[1:3] == (320, 320)


def test_morl_show_plays_the_member_serving_a_preference(monkeypatch, capsys, tmp_path, smoke):
    _, _, run = smoke
    video = tmp_path / "gim_morl.mp4"
    args = [str(run), "preference=0.33,0.67", "--video", str(video), "--every", "5"]
    code, out, err = run_cli(monkeypatch, capsys, "morl", "show", *args)
    assert code == 0, err
    # RFPB's choice for (0.33, 0.67): its own region [medium, medium] (every region holds a policy after testing)
    assert "served by member [medium, medium]" in out
    # each decision's caption numbers the skill as the library does (`gim skills show`), the decision apart
    from gim.morl.playback import decision_caption

    assert decision_caption(3, SKILL_NAMES.index("move_backward"), "move_backward") == (
        f"decision 3: skill {SKILL_NAMES.index('move_backward') + 1}, move backward"
    )
    # the start of the second test block (6 training episodes, 1 per test block), on that episode's layout
    episode, moves = map(int, re.search(r"protocol episode (\d+) \(layout after (\d+) moves\)", out).groups())
    rows = pd.read_csv(run / "episodes.csv")
    assert episode == 7 and moves == int(rows[(rows.phase == "test") & (rows.episode == 7)].layout.iloc[0])
    steps = int(re.search(r"(\d+) steps", out).group(1))
    runs = [r.split(" x") for r in re.search(r"skills: (.*)", out).group(1).split(", ")]  # move_forward x30, ...
    assert {r[0] for r in runs} <= set(SKILL_NAMES)
    assert sum(int(r[1]) if len(r) > 1 else 1 for r in runs) == -(-steps // 5)  # one skill per 5-step decision
    frames = frames_of(video)
    assert frames.shape == (frames_expected(steps, 5), *FRAME)
    assert no_partial_files(tmp_path)


def test_the_member_is_chosen_by_each_methods_own_test_rule():
    from gim.morl.coverage_set import CoverageMember
    from gim.morl.methods.gim_morl import GIMMORL
    from gim.morl.methods.ols import OLS
    from gim.morl.methods.random_actions import RandomActions
    from gim.morl.methods.tlo import TLO

    rfpb = [
        CoverageMember("[low, high]", {}, region=[0, 2], beta=-5.0),
        CoverageMember("[high, low]", {}, region=[2, 0], beta=-1.0),
    ]
    # [medium, medium] is empty: RFPB takes the more robust of its two neighbours
    assert GIMMORL.member_for(rfpb, np.array([0.5, 0.5])).name == "[high, low]"
    assert GIMMORL.member_for(rfpb, np.array([0.1, 0.9])).name == "[low, high]"
    assert GIMMORL.member_for([], np.array([0.5, 0.5])) is None
    values = [
        CoverageMember("a", {}, region=[1.0, 0.0], value=[-10.0, 0.0]),
        CoverageMember("b", {}, region=[0.0, 1.0], value=[-20.0, 20.0]),
    ]
    for cls in (OLS, TLO):
        assert cls.member_for(values, np.array([0.9, 0.1])).name == "a"
        assert cls.member_for(values, np.array([0.3, 0.7])).name == "b"
    assert RandomActions.member_for([], np.array([0.5, 0.5])) is None


def test_skills_show_writes_one_clip_per_skill(monkeypatch, capsys, tmp_path, smoke):
    _, lib, _ = smoke
    folder = tmp_path / "skills"
    code, out, err = run_cli(
        monkeypatch, capsys, "skills", "show", str(lib), "--video", str(folder), "--steps", "4", "--every", "2"
    )
    assert code == 0, err
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{s}.mp4" for s in SKILL_NAMES)
    for s in SKILL_NAMES:
        assert frames_of(folder / f"{s}.mp4").shape == (3, *FRAME), s


def test_the_report_embeds_a_clip_of_gim_morl_or_says_why_not(tmp_path, smoke):
    import shutil

    from gim.evaluation.clips import CLIP_FRAMES, scenario_clips
    from gim.evaluation.report import write_report

    root, _, run = smoke
    md, clips = scenario_clips(root, ["ts"])
    assert list(clips) == ["clip_ts"] and "![GIM-MORL on TS](figures/clip_ts.gif)" in md
    html, mdfile = write_report("\n".join(md), clips, tmp_path / "report")
    gif = tmp_path / "report" / "figures" / "clip_ts.gif"
    n = len(frames_of(gif))
    assert 2 <= n <= CLIP_FRAMES and frames_of(gif).shape[1:] == FRAME
    assert "data:image/gif;base64," in html.read_text() and "figures/clip_ts.gif" in mdfile.read_text()

    bare = tmp_path / "bare" / "morl" / "ts" / "stationary" / "gim_morl" / "seed0"
    bare.mkdir(parents=True)
    shutil.copy(run / "summary.json", bare)  # records without policies (as from MLflow)
    md, clips = scenario_clips(tmp_path / "bare", ["ts"])
    assert not clips and any("TS: no clip" in line and "kept no policies" in line for line in md)
