"""The ceiling: a scripted planner that knows the objects, on the same protocol episodes as every method."""

import numpy as np
import pandas as pd
import pytest

from gim.config import compose
from gim.metrics import normalised_score
from gim.morl.methods import methods, registry
from gim.morl.methods.oracle import heading_action
from gim.morl.protocol import run_protocol


def test_the_oracle_is_the_ceiling_and_no_learner():
    assert registry()["oracle"].role == "ceiling" and methods("ceiling") == ("oracle",)
    assert "oracle" not in methods("paper") and "oracle" not in methods("floor")


def test_normalised_score_by_hand():
    assert normalised_score(-300.0, -800.0, -50.0) == pytest.approx(500 / 750)
    assert normalised_score(-800.0, -800.0, -50.0) == 0.0 and normalised_score(-50.0, -800.0, -50.0) == 1.0
    assert np.isnan(normalised_score(1.0, 5.0, 5.0))  # the oracle not above the floor: undefined


def test_the_heading_controller_spins_then_drives():
    assert heading_action((0.0, 0.0, 0.0), (1.0, 0.0)).tolist() == [1.0, 1.0, 1.0, 1.0]  # straight ahead
    left = heading_action((0.0, 0.0, 0.0), (0.0, 1.0))  # 90 degrees to the left: spin counter-clockwise
    assert left[2] < 0 < left[3]
    a = heading_action((0.0, 0.0, 0.0), (1.0, 0.2))  # a little to the left: the right wheel stays faster
    assert a[1] == 1.0 and a[0] < 1.0 and a[2] == a[3] == 1.0


@pytest.mark.parametrize("scenario", ["ts", "sar", "rg"])
def test_the_oracle_solves_each_scenario_on_the_protocols_episodes(tmp_path, monkeypatch, scenario):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    cfg = compose([f"scenario={scenario}", "method=oracle", f"runs_dir={tmp_path}"])
    summary = run_protocol(cfg, progress=False)
    df = pd.read_csv(tmp_path / "morl" / scenario / "stationary" / "oracle" / "seed0" / "episodes.csv")
    # no training phase; the test episodes are the protocol's, numbered after the training phase's
    assert summary["env_episodes_used"] == {"train": 0, "bookkeeping": 0, "test": 10}
    assert df.episode.tolist() == list(range(int(cfg.protocol.train_episodes), int(cfg.protocol.train_episodes) + 10))
    if scenario == "ts":  # every preference's episode ends at a treasure, the time return its length
        assert (df.return2 > 0).all() and (df.length < 150).all() and (df.return1 == -df.length).all()
    elif scenario == "sar":  # victims found, no fire entered
        assert (df.return1 >= 3).all() and (df.return2 == 0).all()
    else:  # resources brought home, no attack
        assert (df.return1 >= 1).all() and (df.return2 == 0).all()
