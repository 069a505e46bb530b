"""CAPQL, MORL-Baselines' method, playing the project's protocol (the optional extra, ``pip install -e .[peers]``):
refused in one line without it; with it, the protocol's episodes, an update after every control step past the
first 100 (SB3's counting, as every learner's), the replay rule, and a checkpoint that resumes exactly."""

import json
import subprocess
from importlib.util import find_spec

import numpy as np
import pytest

from gim.config import compose
from gim.morl.protocol import run_protocol

from conftest import GIM_CLI

HAVE = find_spec("morl_baselines") is not None
needs_extra = pytest.mark.skipif(not HAVE, reason="MORL-Baselines (the optional extra: pip install -e '.[peers]')")


@pytest.mark.skipif(HAVE, reason="MORL-Baselines is installed here")
def test_without_the_extra_capql_is_refused_in_one_line_and_nothing_is_written(tmp_path):
    out = subprocess.run(
        [*GIM_CLI, "morl", "run", "method=capql", f"runs_dir={tmp_path}"], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "gim: error: method=capql needs morl_baselines, which is not installed; install with "
        "pip install -e '.[peers]' (MORL-Baselines, the optional extra)"
    ]
    assert not (tmp_path / "morl").exists()


def test_capql_is_a_reference_that_gim_reproduce_does_not_sweep():
    from gim.morl.methods import registry
    from gim.reproduce import swept_methods

    assert registry()["capql"].role == "reference"
    assert "capql" not in swept_methods() and "capql" not in swept_methods(extensions=True)


def _cfg(tmp_path, *more):
    return compose(["method=capql", "scenario=ts", f"runs_dir={tmp_path}", *more])


@needs_extra
def test_capql_plays_the_protocols_episodes_and_learns_once_per_control_step(tmp_path, monkeypatch):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    summary = run_protocol(_cfg(tmp_path), progress=False)
    run = tmp_path / "morl" / "ts" / "stationary" / "capql" / "seed0"
    import pandas as pd

    df = pd.read_csv(run / "episodes.csv")
    played = df[df.phase != "bookkeeping"]
    assert played.episode.tolist() == list(range(len(played)))  # the protocol's clock: training, then testing
    assert summary["train_episodes_used"] == int(_cfg(tmp_path).protocol.train_episodes)
    log = json.loads((run / "capql.json").read_text())["log"]
    train_steps = sum(e["steps"] for e in log if e["phase"] == "train")
    assert train_steps == int(df[df.phase == "train"].length.sum())
    # the training weights stay within CAPQL's 22.5 degrees of the equal weight: w1 in [0.29, 0.71] in 2-D
    assert all(0.29 <= e["w1"] <= 0.71 for e in log if e["phase"] == "train")
    manifest = json.loads((run / "coverage_set" / "manifest.json").read_text())
    assert [m["name"] for m in manifest["members"]] == ["conditioned policy"]
    from gim.errors import UserError
    from gim.morl.coverage_set import CoverageSetAgent

    with pytest.raises(UserError, match="capql's coverage set is not played back here"):
        CoverageSetAgent(run)
    assert summary["rules"]["updates_per_control_step"] == 1.0


@needs_extra
def test_a_capql_checkpoint_resumes_exactly(tmp_path):
    import torch

    from gim.envs import make_env
    from gim.morl.methods.capql import CAPQL

    cfg = _cfg(tmp_path, "method.learning_starts=20", "method.batch_size=16")

    def fresh():
        return CAPQL(cfg, make_env(cfg), 0)

    whole = fresh()
    for b in range(4):
        whole.train_block(b, 1)
    half = fresh()
    for b in range(2):
        half.train_block(b, 1)
    half.save(tmp_path / "ckpt")
    resumed = fresh()
    resumed.load(tmp_path / "ckpt")
    resumed.recorder.episode = half.recorder.episode
    for b in range(2, 4):
        resumed.train_block(b, 1)
    a, b = whole.agent.policy.state_dict(), resumed.agent.policy.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert whole.agent.global_step == resumed.agent.global_step > cfg.method.learning_starts
    obs = np.zeros(whole.recorder.observation_space.shape, dtype=np.float32)
    w = np.array([0.3, 0.7], dtype=np.float32)
    np.testing.assert_array_equal(whole.agent.eval(obs, w), resumed.agent.eval(obs, w))


@needs_extra
@pytest.mark.parametrize("relabel", [True, False])
def test_capql_updates_as_every_learner_does_under_the_replay_rule(tmp_path, relabel):
    """An update after each control step past the block's warm-up: ``learning_starts`` steps, or none once the
    kept memory holds ``learning_starts`` transitions; with ``relabel_replay=false`` the memory is emptied and the
    warm-up played again at every block (:func:`gim.ddpg.prepare_replay`)."""
    from gim.envs import make_env
    from gim.morl.methods.capql import CAPQL

    cfg = _cfg(tmp_path, "method.learning_starts=30", "method.batch_size=16", f"protocol.relabel_replay={relabel}")
    m = CAPQL(cfg, make_env(cfg), 0)
    calls = []
    update = m.agent.update
    m.agent.update = lambda: (calls.append(1), update())
    expected, held = 0, 0
    for b in range(4):
        before = len(calls)
        _, records = m.train_block(b, 1)
        steps = sum(r.length for r in records)
        warm = 0 if relabel and held >= 30 else 30
        held = held + steps if relabel else steps
        assert len(calls) - before == max(0, steps - warm)
        assert len(m.agent.replay_buffer) == held
        expected += max(0, steps - warm)
    assert len(calls) == expected > 0
