"""The ``gim`` command line: envs list/show, bad input, unbuilt commands."""

import pytest
from PIL import Image

from gim.config import compose
from gim.errors import UserError

from conftest import run_cli

run = run_cli


@pytest.mark.parametrize(
    "override, message",
    [
        ("scenario=foo", "gim: error: unknown scenario 'foo'; valid choices: arena, rg, sar, ts"),
        ("seeed=3", "gim: error: unknown config key 'seeed'; did you mean 'seed'?"),
        ("seed=abc", "gim: error: bad value 'abc' for seed: expected integer"),
        (
            "env.camera.backend=opengl",
            "gim: error: bad value 'opengl' for env.camera.backend; valid choices: raycast, tiny",
        ),
        ("stationary=maybe", "gim: error: bad value 'maybe' for stationary: expected bool"),
        ("seed", "gim: error: malformed override 'seed'; write overrides as key=value (e.g. seed=3)"),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(monkeypatch, capsys, tmp_path, override, message):
    out_dir = tmp_path / "show"
    code, out, err = run(monkeypatch, capsys, "envs", "show", override, "--out", str(out_dir))
    assert code == 2
    assert err.strip() == message
    assert out == ""
    assert not out_dir.exists()  # nothing half-written


def test_envs_list_prints_every_id_with_its_spaces(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "envs", "list")
    assert code == 0
    ids = ("gim-skills/Arena-v0", "gim/SearchRescue-v0", "gim/TreasureSearch-v0", "gim/ResourceGathering-v0")
    for env_id in ids:
        assert env_id in out
    assert "objectives: [victim, fire]" in out and "objectives: [time, treasure]" in out
    assert "objectives: [resources, enemy]" in out
    assert out.count("Box(0.0, 1.0, (144,), float32)") == 4


def test_envs_show_writes_two_pictures_and_prints_sensors(monkeypatch, capsys, tmp_path):
    code, out, _ = run(monkeypatch, capsys, "envs", "show", "scenario=sar", "seed=3", "--out", str(tmp_path))
    assert code == 0
    assert Image.open(tmp_path / "layout.png").size[0] > 300
    assert Image.open(tmp_path / "camera.png").size == (256, 256)
    assert "sar layout_seed=3" in out
    assert out.count("victim ") == 4 and out.count("fire ") == 4
    lines = out.splitlines()
    sensor_line = lines[next(i for i, s in enumerate(lines) if s.startswith("proximity")) + 1]
    assert len(sensor_line.split()) == 16


def test_gim_morl_run_without_a_library_says_how_to_make_one(monkeypatch, capsys, tmp_path):
    code, out, err = run(monkeypatch, capsys, "morl", "run", "scenario=ts", f"runs_dir={tmp_path}/r")
    assert code == 2 and out == ""
    assert err.strip() == (
        f"gim: error: no skill library under {tmp_path}/r/skills; make one with 'gim skills train' or pass skills=PATH"
    )
    assert not (tmp_path / "r").exists()


def test_compose_applies_overrides_into_the_schema():
    cfg = compose(["scenario=rg", "seed=5", "stationary=false", "scenario.attack_probability=0.5"])
    assert cfg.scenario.name == "rg" and cfg.seed == 5 and cfg.stationary is False
    assert cfg.scenario.attack_probability == 0.5 and cfg.scenario.gold == 2
    assert cfg.env.camera.backend.value == "raycast"


@pytest.mark.parametrize("method", ["gim_morl", "im_morl", "ols", "tlo"])
def test_every_ddpg_has_the_budgets_networks_and_every_benchmark_measures_the_original_ddpgs(method, monkeypatch):
    """400-300 at every budget but smoke (64-64, the tests' speed); a method's own setting wins; gim bench
    measures 400-300 whatever the budget, unless told otherwise."""
    import gim.bench as bench

    for budget, net in (("smoke", [64, 64]), ("default", [400, 300]), ("long", [400, 300]), ("paper", [400, 300])):
        cfg = compose([f"budget={budget}", f"method={method}"])
        assert list(cfg.method.ddpg.net_arch) == list(cfg.skill_learning.ddpg.net_arch) == net
    assert list(compose([f"method={method}", "method.ddpg.net_arch=[32]"]).method.ddpg.net_arch) == [32]
    assert list(compose(["method=capql"]).method.net_arch) == [256, 256]  # the reference keeps its own, smoke too
    seen = []
    monkeypatch.setitem(bench.BENCHMARKS, "nets", (lambda o: seen.append(compose(o)) or {}, "nets", ["budget=smoke"]))
    bench.run_benchmarks("nets", [f"method={method}"])
    bench.run_benchmarks("nets", [f"method={method}", "budget.net_arch=[16,16]"])
    assert [list(c.method.ddpg.net_arch) for c in seen] == [[400, 300], [16, 16]]
    assert [c.budget.name for c in seen] == ["smoke", "smoke"]


def test_scenario_keys_are_checked_against_the_chosen_scenario():
    with pytest.raises(UserError, match="config key 'scenario.victims' does not exist for the chosen scenario"):
        compose(["scenario=ts", "scenario.victims=3"])


def test_reproduce_counts_only_its_own_methods_and_seeds(tmp_path):
    from gim.morl.methods import methods
    from gim.reproduce import finished_runs

    for rel in [
        "ts/stationary/gim_morl/seed0",
        "ts/stationary/gim_morl/seed5",
        "rg/nonstationary/tlo/seed1",
        "ts/stationary/gim_morl/seed6",  # beyond the budget's 6 seeds
        "ts/stationary/random_skills/seed0",  # a project check run beside the pipeline
        "ts/stationary/ols/seed2",  # unfinished: no summary.json
    ]:
        (tmp_path / rel).mkdir(parents=True)
        if "ols" not in rel:
            (tmp_path / rel / "summary.json").write_text("{}")
    assert finished_runs(tmp_path, methods("paper"), 6, "summary.json") == 3
    # at a budget, a summary counts only when it names that budget
    (tmp_path / "ts/stationary/gim_morl/seed0/summary.json").write_text('{"budget": "default"}')
    (tmp_path / "ts/stationary/gim_morl/seed5/summary.json").write_text('{"budget": "smoke"}')
    (tmp_path / "rg/nonstationary/tlo/seed1/summary.json").write_text("not json")
    assert finished_runs(tmp_path, methods("paper"), 6, "summary.json", "default") == 1
    assert finished_runs(tmp_path, methods("paper"), 6, "summary.json", "smoke") == 1


def test_reproduce_projects_each_run_from_its_budget_and_this_machines_step_costs():
    from gim.reproduce import run_seconds

    cfg = compose(["budget=default"])
    secs = run_seconds(cfg, {"floor": 0.001, "learner": 0.005, "tlo": 0.006, "oracle": 0.003})
    # phase 1: 40 cycles x 4 practice episodes x 150 steps at the learner's cost, 40 x 10 skills x 1 evaluation
    # episode x 150 steps at the floor's
    assert secs["skills"] == pytest.approx(40 * 4 * 150 * 0.005 + 40 * 10 * 150 * 0.001)
    # a learner: 88 training and 10 x 10 test episodes (learning online); TLO at its own step; a floor the test
    # only, the ceiling the test only at its planner's step
    assert secs["im_morl"] == pytest.approx((88 + 100) * 150 * 0.005)
    assert secs["tlo"] == pytest.approx((88 + 100) * 150 * 0.006)
    assert secs["random_actions"] == pytest.approx(100 * 150 * 0.001)
    assert secs["oracle"] == pytest.approx(100 * 150 * 0.003)


def test_reproduce_prints_an_eta_at_the_pace_of_the_runs_finished_since_it_started(tmp_path, monkeypatch):
    import json
    import time

    from gim.reproduce import ETA_ENV, eta_line

    secs = {"skills": 100.0, "ols": 50.0}
    start = time.time() - 300  # started 5 minutes ago
    state = {"runs_dir": str(tmp_path), "seeds": 2, "names": ["ols"], "secs": secs, "start": start}
    # 2 skills runs and 4 OLS runs: 400 projected seconds; one skills run was finished before the start
    monkeypatch.setenv(ETA_ENV, json.dumps({**state, "total": 400.0, "done_at_start": 100.0}))
    (tmp_path / "skills/gime/seed0").mkdir(parents=True)
    (tmp_path / "skills/gime/seed0/metrics.json").write_text("{}")
    assert eta_line() == ""  # nothing finished since the start: no pace yet
    (tmp_path / "morl/ts/stationary/ols/seed0").mkdir(parents=True)
    (tmp_path / "morl/ts/stationary/ols/seed0/summary.json").write_text("{}")
    # 50 projected seconds in 300 s of wall time: the 250 left take 1500 s = 0.4 h
    assert eta_line().endswith("(in 0.4 h)")
    monkeypatch.delenv(ETA_ENV)
    assert eta_line() == ""


def test_reproduce_status_counts_finished_and_checkpointed_runs_and_runs_nothing(tmp_path, monkeypatch, capsys):
    import json

    from gim import runs

    root = tmp_path / "runs"

    def finish(rel, budget="smoke"):
        (root / rel).mkdir(parents=True)
        marker = "metrics.json" if rel.startswith("skills") else "summary.json"
        (root / rel / marker).write_text(json.dumps({} if marker == "metrics.json" else {"budget": budget}))

    for rel in ["skills/gime/seed0", "skills/random/seed1", "morl/ts/stationary/ols/seed0"]:
        finish(rel)
    finish("morl/sar/nonstationary/tlo/seed1")
    finish("morl/ts/stationary/ols/seed2")  # beyond smoke's 2 seeds: not this pipeline's
    finish("morl/rg/nonstationary/oracle/seed0", budget="default")  # finished at another budget
    runs.write_state(root / "morl/rg/stationary/im_morl/seed1/checkpoint", {"blocks_done": 7})
    runs.write_state(root / "skills/gime/seed1/checkpoint", {"cycle_done": 0})
    (root / "morl/ts/nonstationary/tlo/seed0/checkpoint").mkdir(parents=True)
    (root / "morl/ts/nonstationary/tlo/seed0/checkpoint/state.json").write_text("{half")
    before = sorted(p.relative_to(root) for p in root.rglob("*"))
    code, out, err = run(monkeypatch, capsys, "reproduce", "--status", f"runs_dir={root}")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == f"budget smoke, 2 seeds, under {root}"
    # smoke: 3 cycles; 6 training blocks of 1 episode and 10 test blocks
    assert lines[1:3] == [
        "phase 1: skill runs: 2 of 4 finished, 1 under way",
        "  under way: gime seed1, cycle 1 of 3 checkpointed",
    ]
    assert lines[3:5] == [
        "phase 2: method runs: 2 of 84 finished, 1 under way",
        "  under way: im_morl rg stationary seed1, block 7 of 16 checkpointed",
    ]
    assert lines[5] == "  finished at budget default, not smoke: oracle rg nonstationary seed0"
    assert lines[6].startswith("  unreadable: tlo ts nonstationary seed0: unreadable checkpoint ")
    header, rows = lines[7].split(), {line.split()[0]: line.split()[1:] for line in lines[8:]}
    assert header[1:3] == ["sar/stationary", "sar/nonstationary"] and header[3] == "ts/stationary"
    assert rows["ols"][2] == "1/2" and rows["tlo"][1] == "1/2" and rows["gim_morl"] == ["0/2"] * 6
    assert rows["oracle"] == ["0/2"] * 6
    assert sorted(p.relative_to(root) for p in root.rglob("*")) == before  # nothing written, no MLflow store
    code, out, _ = run(monkeypatch, capsys, "reproduce", "--status", f"runs_dir={tmp_path / 'none'}")
    assert code == 0 and out.splitlines()[0].endswith("(no such folder: nothing has run there)")
    assert not (tmp_path / "none").exists()


def test_gim_in_process_answers_as_a_subprocess_would_with_warnings_and_log_lines_in_stderr(tmp_path, monkeypatch):
    import logging
    import os
    import warnings

    import gim.reproduce

    from conftest import gim_in_process

    def noisy(st):
        for _ in range(2):  # one place: a fresh interpreter shows it once
            warnings.warn("a user warning", UserWarning, stacklevel=1)
        warnings.warn("a deprecation", DeprecationWarning, stacklevel=1)  # hidden outside __main__ by default
        logging.getLogger("gim.test").warning("a log warning")
        logging.getLogger("gim.test").info("an info line")  # below WARNING: not shown
        return "status text"

    monkeypatch.setattr(gim.reproduce, "format_status", noisy)
    before = dict(os.environ)
    done = gim_in_process("reproduce", "--status", f"runs_dir={tmp_path}", env={"GIM_TEST_ONLY": "1"})
    assert (done.returncode, done.stdout) == (0, "status text\n")
    lines = done.stderr.splitlines()
    assert sum("UserWarning: a user warning" in line for line in lines) == 1
    assert "a log warning" in lines and not any("deprecation" in x or "info line" in x for x in lines)
    assert dict(os.environ) == before  # the variable set for the call is gone
    done = gim_in_process("reproduce", "--status", "seed=abc")
    assert done.returncode == 2 and done.stderr == "gim: error: bad value 'abc' for seed: expected integer\n"
