"""A new scenario is one class and one config file: built in the test folder alone (``beacon_scenario.py``),
registered, checked with Gymnasium's env checker and run through a smoke ``gim morl run``."""

import json
import shutil

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from gim.config import compose, config_dir

BEACON_YAML = """defaults:
  - beacon_schema
  - _self_

name: beacon
target: beacon_scenario:Beacon
bonus: 3.0
tlo_objective: 0
tlo_thresholds: [10.0, 50.0]
hv_reference: [0.0, -151.0]
"""


@pytest.fixture
def with_beacon(tmp_path, monkeypatch):
    conf = tmp_path / "conf"
    shutil.copytree(config_dir(), conf)
    (conf / "scenario" / "beacon.yaml").write_text(BEACON_YAML)
    monkeypatch.setenv("GIM_CONFIG_DIR", str(conf))
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    from gim.envs import register_envs

    register_envs()
    yield tmp_path
    gym.registry.pop("gim/Beacon-v0", None)


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")
def test_a_new_scenario_registers_its_id_config_and_objectives_and_passes_check_env(with_beacon):
    from gim.envs.scenarios import registry, scenarios
    from gim.envs.wrappers import LinearScalarisation

    assert registry()["beacon"] == "beacon_scenario:Beacon"
    assert "beacon" in scenarios() and "arena" not in scenarios()
    cfg = compose(["scenario=beacon", "scenario.radius=0.8"])
    assert cfg.scenario.bonus == 3.0 and cfg.scenario.radius == 0.8  # the YAML and an override reach the schema
    env = gym.make("gim/Beacon-v0", layout_seed=2, disable_env_checker=True)
    u = env.unwrapped
    assert u.reward_dim == 2 and u.scenario.objectives == ("beacon", "time") and "beacon" in u.__doc__
    check_env(LinearScalarisation(env, np.array([0.5, 0.5])), skip_render_check=True)
    u.reset(seed=0, options={"pose": (*u.objects[0].xy, 0.0)})  # on the beacon: the bonus of the default config
    _, r, *_ = env.step(np.zeros(4, dtype=np.float32))
    np.testing.assert_array_equal(r, [2.0, -1.0])
    env.close()


def test_a_new_scenario_runs_a_smoke_gim_morl_run_and_draws_its_zone(with_beacon):
    import os
    import subprocess
    import sys
    from pathlib import Path

    from gim.envs import make_env
    from gim.envs.render import top_down_rgb

    env_vars = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), *sys.path])}
    command = ["morl", "run", "scenario=beacon", "method=im_morl", f"runs_dir={with_beacon}"]
    out = subprocess.run(
        [sys.executable, "-m", "gim.cli", *command],
        capture_output=True,
        text=True,
        timeout=300,
        env=env_vars,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    run = with_beacon / "morl" / "beacon" / "stationary" / "im_morl" / "seed0"
    summary = json.loads((run / "summary.json").read_text())
    assert summary["scenario"] == "beacon" and summary["train_episodes_used"] == 6
    assert len(summary["median_scalarised"]) == 10 and all(len(v) == 2 for v in summary["mean_vector_returns"])
    cfg = compose(["scenario=beacon", f"runs_dir={with_beacon}"])
    env = make_env(cfg)
    env.reset(seed=0)
    picture = top_down_rgb(env)
    assert picture.ndim == 3 and picture.shape[2] == 3
    env.close()


def test_a_registry_entry_naming_a_missing_class_is_one_clear_error(tmp_path, monkeypatch):
    from gim.errors import UserError

    conf = tmp_path / "conf"
    shutil.copytree(config_dir(), conf)
    (conf / "scenario" / "ghost.yaml").write_text("name: ghost\ntarget: no_such_module:Ghost\n")
    monkeypatch.setenv("GIM_CONFIG_DIR", str(conf))
    with pytest.raises(UserError, match="scenario target 'no_such_module:Ghost' cannot be imported"):
        compose(["scenario=ghost"])


def test_a_scenario_module_may_import_gim_config_whatever_is_imported_first(with_beacon):
    """A scenario module of one's own that imports ``gim.config`` at its top: composing a config first (which
    registers the env ids, importing every scenario module) and making the env first both work."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    module = with_beacon / "config_first_beacon.py"
    module.write_text(
        "from gim.config import ScenarioConfig, compose  # noqa: F401\nfrom beacon_scenario import Beacon\n"
    )
    conf = Path(os.environ["GIM_CONFIG_DIR"]) / "scenario" / "beacon.yaml"
    conf.write_text(BEACON_YAML.replace("beacon_scenario:Beacon", "config_first_beacon:Beacon"))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(with_beacon), str(Path(__file__).parent), *sys.path])}
    for first in (
        "from gim.config import compose; print(compose(['scenario=beacon']).scenario.bonus)",
        "import gymnasium as gym, gim.envs; print(gym.make('gim/Beacon-v0').unwrapped.scenario.cfg.bonus)",
    ):
        out = subprocess.run([sys.executable, "-c", first], capture_output=True, text=True, env=env, timeout=120)
        assert out.returncode == 0 and out.stdout.strip().splitlines()[-1] in ("3.0", "2.0"), out.stderr[-1500:]
