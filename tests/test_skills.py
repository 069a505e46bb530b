"""Phase 1: the skill rewards, the samplers, the library and the learning cycle."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from gim.config import compose
from gim.errors import UserError
from gim.metrics import exploration_ratio, success_ratio_last_cycles
from gim.skills import rewards as R
from gim.skills.env import SkillEnv, view_side
from gim.skills.library import SkillLibrary, actor_network
from gim.skills.samplers import GimeSampler, RandomSampler, predictor_network

from conftest import GIM_CLI, gim_in_process, run_sweep

FAR = np.full(16, 1.0)


def x(fl, fr, dl, dr, rpm=0.0, distances=FAR, **kw):
    return R.SkillInput(fl, fr, dl, dr, rpm, np.asarray(distances), **kw)


FWD, BACK = {"forward": 0.05}, {"forward": -0.05}
CCW, CW = {"yaw_rate": 0.1}, {"yaw_rate": -0.1}


def test_equal_forces_both_forward_and_moving():
    s = x(0.5, 0.5, 1, 1, rpm=0.5, **FWD)
    assert R.move_forward(s) == 1.0 and R.turn_right(s) == 0.0 and R.turn_left(s) == 0.0
    assert R.move_backward(s) == 0.0 and R.quick_forward(s) == 0.5  # rewarded by its rpm from zero up
    assert R.quick_forward(x(0.9, 0.9, 1, 1, rpm=0.9, **FWD)) == 0.9


def test_zero_force_is_not_movement():
    """The probe's finding: [-1, -1, -1, -1] is zero force on equal wheels and stood still at "success 1.00"."""
    still = x(0.0, 0.0, -1, -1, rpm=0.0)
    assert R.move_backward(still) == 0.0 and R.quick_backward(still) == 0.0
    assert R.move_forward(x(0.0, 0.0, 1, 1)) == 0.0
    assert R.move_backward(x(0.3, 0.3, -1, -1, rpm=0.3, forward=-0.019)) == 0.0  # under V_MIN
    assert R.move_backward(x(0.3, 0.3, -1, -1, rpm=0.3, forward=-R.V_MIN)) == 1.0


def test_force_tolerance_is_a_tenth_of_f_max():
    assert R.move_forward(x(0.5, 0.6, 1, 1, rpm=0.5, **FWD)) == 1.0
    assert R.move_forward(x(0.5, 0.61, 1, 1, rpm=0.5, **FWD)) == 0.0
    assert R.move_forward(x(0.5, 0.5, 1, -1, rpm=0.5, **FWD)) == 0.0


def test_a_quick_skill_is_faster_than_its_plain_one():
    fast = x(1.0, 1.0, 1, 1, rpm=0.95, **FWD)
    assert R.move_forward(fast) == 0.0 and R.quick_forward(fast) == 0.95  # plain: rpm at most 0.6
    assert R.move_forward(x(0.6, 0.6, 1, 1, rpm=0.6, **FWD)) == 1.0
    spin = x(0.2, 1.0, 1, 1, rpm=0.7, **CCW)
    assert R.turn_right(spin) == 0.0 and R.quick_turn_right(spin) == 0.7
    pivot = x(0.0, 1.0, 1, 1, rpm=0.5, **CCW)  # one wheel still: the plain turn's corner pays a quick turn nothing
    assert R.turn_right(pivot) == 1.0 and R.quick_turn_right(pivot) == 0.0
    # quick forward is paid from zero up, and its episode succeeds only at a mean rpm no plain move may reach
    slow = x(0.5, 0.5, 1, 1, rpm=0.5, **FWD)
    assert R.quick_forward(slow) == 0.5 < R.quick_forward(fast)
    qf = R.skill_by_name("quick_forward")
    assert R.QUICK_SUCCESS > R.RPM_PLAIN_MAX and qf.threshold == R.QUICK_SUCCESS
    assert not R.episode_succeeds(qf, [R.quick_forward(slow)] * 10)
    assert not R.episode_succeeds(qf, [R.RPM_PLAIN_MAX] * 10) and R.episode_succeeds(qf, [0.7] * 10)
    # a quick turn's rewarded steps are all above 0.6: a mean of 0.5 needs most of them
    qtr = R.skill_by_name("quick_turn_right")
    assert R.episode_succeeds(qtr, [0.7] * 8 + [0.0] * 2) and not R.episode_succeeds(qtr, [0.7] * 7 + [0.0] * 3)


def test_turns_follow_the_table_as_written_and_must_turn():
    more_right = x(0.2, 0.9, 1, 1, rpm=0.4, **CCW)  # more force on the right wheel turns counter-clockwise
    assert R.turn_right(more_right) == 1.0 and R.turn_left(more_right) == 0.0
    assert R.quick_turn_right(x(0.5, 1.0, 1, 1, rpm=0.75, **CCW)) == 0.75 and R.quick_turn_left(more_right) == 0.0
    more_left = x(0.9, 0.2, 1, 1, rpm=0.3, **CW)
    assert R.turn_left(more_left) == 1.0 and R.quick_turn_left(x(1.0, 0.5, 1, 1, rpm=0.7, **CW)) == 0.7
    assert R.turn_right(x(0.2, 0.9, 1, -1, **CCW)) == 0.0  # directions must both be forward
    # nearly equal forces drive nearly straight: the rpm reward no longer pays for it
    straight = x(0.95, 1.0, 1, 1, rpm=0.97, yaw_rate=0.03)
    assert R.quick_turn_right(straight) == 0.0 and R.turn_right(straight) == 0.0


def test_backward_skills():
    s = x(0.4, 0.45, -1, -1, rpm=0.25, **BACK)
    assert R.move_backward(s) == 1.0 and R.quick_backward(s) == 0.25 and R.move_forward(s) == 0.0
    assert R.quick_backward(x(0.4, 0.45, -1, -1, rpm=0.25, **FWD)) == 0.0  # must move backward


def test_rpm_skills_scale_with_rpm():
    for rpm in (0.3, 0.65, 1.0):
        assert R.quick_forward(x(1, 1, 1, 1, rpm=rpm, **FWD)) == rpm
        assert R.quick_backward(x(1, 1, -1, -1, rpm=rpm, **BACK)) == rpm


def test_bounce_back_must_move_away_from_the_obstacle():
    d = np.full(16, 1.0)
    d[5] = 0.45
    assert R.bounce_back(x(0, 0, 1, 1, distances=d, start_nearest=0.25)) == 0.0  # 0.2 farther, over tau
    assert R.bounce_back(x(0, 0, 1, 1, distances=d, start_nearest=0.4)) == -1.0  # not yet 0.1 farther
    d[5] = 0.29
    assert R.bounce_back(x(0, 0, 1, 1, distances=d, start_nearest=0.1)) == -1.0  # under tau
    d[5] = 0.25
    assert R.bounce_back(x(0, 0, 1, 1, distances=d, start_nearest=0.25)) == -1.0  # standing still


def test_turn_around_is_a_heading_change():
    assert R.turn_around(x(0, 0, 1, 1, heading_change_deg=0)) == 0.0
    assert R.turn_around(x(0, 0, 1, 1, heading_change_deg=75)) == 0.5  # a share of the 150 degrees
    assert R.turn_around(x(0, 0, 1, 1, heading_change_deg=149)) < 1.0
    assert R.turn_around(x(0, 0, 1, 1, heading_change_deg=150)) == 1.0
    assert R.turn_around(x(0, 0, 1, 1, heading_change_deg=180)) == 1.0
    # the start obstacle in the other half of the view is no longer enough: standing still can show that
    assert R.turn_around(x(0, 0, 1, 1, start_side=-1, obstacle_side=+1, heading_change_deg=0)) == 0.0
    # a success needs a step at 1: a turn short of 150 degrees never succeeds
    ta = R.skill_by_name("turn_around")
    assert not R.episode_succeeds(ta, [R.turn_around(x(0, 0, 1, 1, heading_change_deg=d)) for d in range(0, 150, 10)])
    assert view_side(np.array([3, 10, 31]), 64) == -1 and view_side(np.array([31, 32]), 64) == 0


def test_the_skill_env_measures_what_the_robot_did():
    env = SkillEnv("move_forward")
    env.reset(seed=0)
    _, r_full, *_ = env.step(np.array([1.0, 1.0, 1.0, 1.0], dtype=np.float32))  # full force: too fast for plain
    _, r_still, *_ = env.step(np.array([-1.0, -1.0, 1.0, 1.0], dtype=np.float32))  # zero force: coasting
    for _ in range(3):
        _, r_mid, *_ = env.step(np.array([0.0, 0.0, 1.0, 1.0], dtype=np.float32))  # half force, equal wheels
    assert (r_full, r_still, r_mid) == (0.0, 0.0, 1.0)
    env.close()


def test_success_rule_per_skill():
    fwd = R.skill_by_name("move_forward")
    assert R.episode_succeeds(fwd, [1.0] * 8 + [0.0] * 2)
    assert not R.episode_succeeds(fwd, [1.0] * 7 + [0.0] * 3)
    bb = R.skill_by_name("bounce_back")
    assert R.episode_succeeds(bb, [-1.0] * 2 + [0.0] * 8) and not R.episode_succeeds(bb, [-1.0] * 3 + [0.0] * 7)
    ta = R.skill_by_name("turn_around")
    assert R.episode_succeeds(ta, [0.0] * 9 + [1.0]) and not R.episode_succeeds(ta, [0.0] * 10)
    assert [s.name for s in R.SKILLS][:4] == ["move_forward", "move_backward", "turn_right", "turn_left"]
    assert len(R.SKILLS) == 10


def test_bounce_back_episodes_start_facing_an_obstacle():
    env = SkillEnv("bounce_back")
    for seed in range(5):
        env.reset(seed=seed)
        assert env.arena.last_sensors[[2, 3, 4, 5]].min() * env.arena.sensors.range < 0.3
    env.close()


def test_gime_predictor_has_the_paper_layers():
    net = predictor_network(10, 0.35)
    linears = [m for m in net if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(10, 32), (32, 16), (16, 8), (8, 1)]
    kinds = [type(m).__name__ for m in net]
    assert kinds == ["Linear", "ReLU", "Dropout", "Linear", "ReLU", "Dropout", "Linear", "Tanh", "Linear", "Sigmoid"]
    assert all(m.p == 0.35 for m in net if isinstance(m, torch.nn.Dropout))
    g = GimeSampler(10, seed=0)
    assert g.optimizer.param_groups[0]["lr"] == 0.085


def test_gime_samples_the_changing_skill_more_than_the_constant_one():
    rng = np.random.default_rng(2024)
    g = GimeSampler(2, seed=7)
    counts = np.zeros(2, dtype=int)
    for _ in range(100):
        k = g.choose()
        counts[k] += 1
        g.update(k, np.array([rng.uniform(), 0.5]))  # skill 0 keeps changing, skill 1 is constant
    assert counts[0] > 1.5 * counts[1]
    r = RandomSampler(2, seed=7)
    rc = np.bincount([r.choose() for _ in range(100)], minlength=2)
    assert abs(rc[0] - rc[1]) < 30


def test_skill_metrics_on_a_hand_computed_case():
    success = np.array([[0.0, 1.0], [0.5, 1.0], [1.0, 0.0]])
    np.testing.assert_allclose(success_ratio_last_cycles(success, last=2), [0.75, 0.5])
    np.testing.assert_allclose(exploration_ratio([0, 1, 1, 1], 3), [0.25, 0.75, 0.0])


def _library(tmp_path, obs=144, seed=0):
    import gymnasium as gym

    torch.manual_seed(seed)
    actors = {n: actor_network(obs, 4, [32, 16]) for n in R.SKILL_NAMES}
    space = gym.spaces.Box(0, 1, (obs,))
    act = gym.spaces.Box(-1, 1, (4,))
    SkillLibrary.save(tmp_path / "lib", actors, space, act, [32, 16], {"seed": 0}, {"success": {}, "exploration": {}})
    return actors, tmp_path / "lib"


def test_library_round_trips_with_identical_actions(tmp_path):
    actors, folder = _library(tmp_path)
    lib = SkillLibrary.load(folder)
    obs = np.random.default_rng(0).uniform(0, 1, (5, 144)).astype(np.float32)
    for name in R.SKILL_NAMES:
        for o in obs:
            expected = actors[name](torch.as_tensor(o)[None]).detach().numpy()[0]
            np.testing.assert_array_equal(lib.act(name, o), expected)
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["skills"] == list(R.SKILL_NAMES) and manifest["observation_space"]["shape"] == [144]
    assert set(load_file(str(folder / "skills.safetensors"))) >= {"move_forward.0.weight", "turn_around.4.bias"}


def test_library_with_mismatched_spaces_is_refused(tmp_path):
    _, folder = _library(tmp_path, obs=144)
    lib = SkillLibrary.load(folder)
    env = SkillEnv("move_forward", env_config={"camera": {"format": "image"}})
    expected = r"spaces \(observation 144, action 4\) do not match the env \(observation 4112"
    with pytest.raises(UserError, match=expected):
        lib.check_spaces(env.observation_space, env.action_space)
    env.close()


def test_cli_refuses_a_corrupt_or_mismatched_library_with_exit_code_2(tmp_path):
    _, folder = _library(tmp_path)
    out = gim_in_process("skills", "show", str(folder), "env.camera.format=image")  # (bad sampler: a subprocess)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "gim: error: skill library spaces (observation 144, action 4) do not match the env (observation 4112,"
        " action 4); train a library with the same env.camera settings"
    ]
    weights = folder / "skills.safetensors"
    weights.write_bytes(weights.read_bytes()[:-10] + b"0123456789")
    out = gim_in_process("skills", "show", str(folder))
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"gim: error: corrupt skill library {folder}: skills.safetensors does not match its checksum"
    )


def _train(runs_dir: Path, *extra: str, kill_after_cycle: int | None = None):
    cmd = [*GIM_CLI, "skills", "train", f"runs_dir={runs_dir}", "seed=3", "sampler=gime", *extra]
    env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{runs_dir}/mlflow.db")
    if kill_after_cycle is None:
        return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    state = runs_dir / "skills" / "gime" / "seed3" / "checkpoint" / "state.json"
    deadline = time.time() + 240
    while time.time() < deadline:
        if state.is_file() and json.loads(state.read_text())["cycle_done"] >= kill_after_cycle:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    return None


def test_a_killed_run_resumes_to_the_same_library_and_metrics(tmp_path):
    extra = ("skill_learning.cycles=4",)
    done = _train(tmp_path / "whole", *extra)
    assert done.returncode == 0, done.stderr
    _train(tmp_path / "killed", *extra, kill_after_cycle=1)
    run = tmp_path / "killed" / "skills" / "gime" / "seed3"
    assert not (run / "library").exists()  # it really was stopped mid-way
    resumed = _train(tmp_path / "killed", *extra)
    assert resumed.returncode == 0, resumed.stderr
    assert "resuming" in resumed.stderr
    a = load_file(str(tmp_path / "whole" / "skills" / "gime" / "seed3" / "library" / "skills.safetensors"))
    b = load_file(str(run / "library" / "skills.safetensors"))
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k
    whole = tmp_path / "whole" / "skills" / "gime" / "seed3"
    assert (whole / "cycles.csv").read_text() == (run / "cycles.csv").read_text()
    assert (whole / "metrics.json").read_text() == (run / "metrics.json").read_text()
    again = _train(tmp_path / "killed", *extra)  # a finished run is not redone
    assert again.returncode == 0 and "already finished" in again.stderr


def test_bad_sampler_is_one_line_exit_2_and_writes_nothing(tmp_path):
    out = subprocess.run(
        [*GIM_CLI, "skills", "train", "sampler=curious", f"runs_dir={tmp_path}/r"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    assert out.stderr.strip() == "gim: error: unknown sampler 'curious'; valid choices: gime, random"
    assert not (tmp_path / "r").exists()


def test_compose_budget_sets_the_skill_cycle():
    cfg = compose(["budget=paper"])
    assert (cfg.skill_learning.cycles, cfg.skill_learning.episodes_per_cycle) == (100, 2500)


def test_a_joblib_sweep_records_two_child_runs_under_one_parent(tmp_path):
    args = ("skills", "train", "-m", "seed=0,1", "sampler=random", "skill_learning.cycles=1", "hydra/launcher=joblib")
    parents, children = run_sweep(tmp_path, *args)
    assert len(parents) == 1 and len(children) == 2
    assert {c.data.tags["mlflow.parentRunId"] for c in children} == {parents[0].info.run_id}
    assert sorted(c.data.params["seed"] for c in children) == ["0", "1"]
    assert all(c.info.status == "FINISHED" for c in children)
    for seed in (0, 1):
        assert (tmp_path / "skills" / "random" / f"seed{seed}" / "library" / "manifest.json").is_file()


def test_gime_practises_every_skill_once_before_its_q_learner_chooses():
    g = GimeSampler(10, seed=3)
    first = []
    for _ in range(10):
        k = g.choose()
        first.append(k)
        g.update(k, np.full(10, 0.5))
    assert sorted(first) == list(range(10)) and first != list(range(10))
    state = g.state_dict()
    assert state["visits"] == [1] * 10


def _library_of(tmp_path, outputs: dict[str, list[float]], default=(-1.0, -1.0, 1.0, 1.0)):
    """A library whose skill ``name`` always outputs ``outputs[name]`` (every other skill: ``default``)."""
    import gymnasium as gym

    actors = {}
    for name in R.SKILL_NAMES:
        net = actor_network(144, 4, [8])
        target = np.clip(np.asarray(outputs.get(name, default), dtype=np.float32), -0.999, 0.999)
        with torch.no_grad():
            for p in net.parameters():
                p.zero_()
            net[-2].bias.copy_(torch.atanh(torch.as_tensor(target)))
        actors[name] = net
    SkillLibrary.save(tmp_path / "lib", actors, gym.spaces.Box(0, 1, (144,)), gym.spaces.Box(-1, 1, (4,)), [8], {}, {})
    return SkillLibrary.load(tmp_path / "lib")


def test_the_behaviour_check_fails_a_skill_that_stands_still_and_passes_one_that_drives(tmp_path):
    from gim.skills.check import check_library, format_check

    lib = _library_of(
        tmp_path,
        {
            "move_forward": [-1.0, -1.0, -1.0, -1.0],  # zero force, backward: the probe's "success 1.00" skill
            "quick_forward": [1.0, 1.0, 1.0, 1.0],  # full force on both wheels, forward
            "turn_right": [-0.6, 0.6, 1.0, 1.0],  # more force on the right wheel: counter-clockwise
            "quick_turn_right": [0.2, 1.0, 1.0, 1.0],
            "turn_around": [1.0, 1.0, -1.0, 1.0],  # spin in place
        },
    )
    check = check_library(lib, poses=12, steps=20)
    assert not check["move_forward"]["passed"]
    assert abs(check["move_forward"]["behaviour"]["forward"]) < 0.005  # it stands still
    assert check["quick_forward"]["behaviour"]["forward"] > 0.05
    assert check["turn_right"]["passed"] and check["turn_right"]["behaviour"]["yaw"] > 0.05
    assert check["turn_around"]["passed"] and check["turn_around"]["behaviour"]["heading_change_deg"] >= 150
    # quick forward drives, but its plain partner stands still: faster than it, and passes
    assert check["quick_forward"]["passed"]
    text = format_check(check)
    assert "move_forward" in text and "FAIL (forward >= 0.02 m/step)" in text
    assert text.splitlines()[-1] == f"{sum(r['passed'] for r in check.values())} of 10 skills pass"
    # GIM-MORL's skill line is this check's order; a process keeps the check per library weights, so once turn
    # right stands still (its weights changed in memory) the line is measured again and drops it
    from gim.morl.methods.gim_morl import skill_line
    from gim.skills.check import behaviour_order

    cfg = compose(["method=gim_morl", "method.skill_order=behaviour"])
    line = skill_line(cfg, lib)
    assert line == behaviour_order(check) and "turn_right" in line and "move_forward" not in line
    with torch.no_grad():
        lib.actors["turn_right"][-2].bias.fill_(float(np.arctanh(-0.999)))  # zero force on every wheel
    again = skill_line(cfg, lib)
    assert "turn_right" not in again and again == behaviour_order(check_library(lib))


def test_a_trained_smoke_librarys_behaviour_check_and_its_phase_1_params(tmp_path, monkeypatch):
    import mlflow

    from gim.skills.check import check_library
    from gim.skills.trainer import train_skills

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    cfg = compose([f"runs_dir={tmp_path}", "sampler=random"])
    summary = train_skills(cfg, progress=False)
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/mlflow.db")
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    params = run.data.params
    assert params["sampler.name"] == "random" and params["skill_learning.cycles"] == "3"
    assert not any(k.startswith(("method.", "scenario.", "protocol.")) or k == "stationary" for k in params)
    assert run.data.tags["gim.version"] and len(run.data.tags["mlflow.source.git.commit"]) == 40
    folder = tmp_path / "skills" / "random" / "seed0" / "library"
    stored = json.loads((folder / "check.json").read_text())
    assert summary["check"] == {n: r["passed"] for n, r in stored.items()}
    again = check_library(SkillLibrary.load(folder))
    assert again == stored  # seeded: the same poses, the same measurements
    # each practised skill's actor's mean |pre-tanh| on the states it practised in; none for one never practised
    pre = summary["pre_tanh"]
    assert {n for n, v in pre.items() if v is None} == {n for n, e in summary["exploration"].items() if e == 0}
    assert all(0 < v < 50 for v in pre.values() if v is not None)
    assert json.loads((tmp_path / "skills/random/seed0/metrics.json").read_text())["pre_tanh"] == pre


def test_phase_1s_actors_have_the_pre_tanh_bound_for_both_samplers_and_phase_2s_have_ddpgs_loss():
    """The bound is phase 1's (``skill_learning.ddpg``, one node for GIME and random alike); phase 2's learners
    keep DDPG's loss."""
    from gim.ddpg import SkillDDPG, make_ddpg

    for sampler in ("gime", "random"):
        cfg = compose([f"sampler={sampler}", "budget=default"])
        assert cfg.skill_learning.ddpg.pre_tanh_penalty == 0.01
        env = SkillEnv(R.SKILLS[0])
        assert make_ddpg(SkillDDPG, env, cfg.skill_learning.ddpg, 0).pre_tanh_penalty == 0.01
        env.close()
    for method in ("gim_morl", "im_morl", "ols", "tlo"):
        assert compose([f"method={method}"]).method.ddpg.pre_tanh_penalty == 0.0


def test_the_behaviour_order_puts_alike_skills_side_by_side():
    from gim.skills.check import behaviour_order

    def b(fwd, yaw, ok=True):
        return {"behaviour": {"forward": fwd, "yaw": yaw}, "passed": ok}

    check = {
        "move_forward": b(0.05, 0.0),
        "move_backward": b(-0.05, 0.0),
        "turn_right": b(0.0, 0.2),
        "turn_left": b(0.0, -0.2),
        "quick_forward": b(0.09, 0.0),
        "quick_backward": b(-0.09, 0.0, ok=False),  # idle: dropped
        "quick_turn_right": b(0.05, 0.1),
        "quick_turn_left": b(0.05, -0.1),
        "bounce_back": b(-0.06, 0.01),
        "turn_around": b(0.0, 0.3),
    }
    line = behaviour_order(check)
    assert "quick_backward" not in line and len(line) == 9
    pos = {n: i for i, n in enumerate(line)}
    # the forward movers sit together, flanked by the forward turns, the backward movers at one end
    assert abs(pos["move_forward"] - pos["quick_forward"]) == 1
    assert {line[0], line[-1]} & {"move_backward", "bounce_back"}
    assert (
        abs(pos["quick_turn_right"] - pos["move_forward"]) <= 2
        and abs(pos["quick_turn_left"] - pos["move_forward"]) <= 2
    )


def test_a_skills_run_begun_under_other_rewards_is_not_resumed(monkeypatch, tmp_path):
    """The skill rewards' version is in the phase-1 config hash (a checkpoint of version 1 is refused) and in
    the library's manifest."""
    from gim import runs
    from gim.skills import trainer

    cfg = compose(["sampler=gime"])
    now = trainer.config_hash(cfg)
    monkeypatch.setattr(trainer, "SKILL_REWARDS_VERSION", 1)
    before = trainer.config_hash(cfg)
    assert before != now
    with pytest.raises(UserError):
        runs.check_same_config({"config_hash": before}, now, tmp_path)
    assert R.SKILL_REWARDS_VERSION == 2
    _, folder = _library(tmp_path)
    assert json.loads((folder / "manifest.json").read_text())["skill_rewards_version"] == 2


def test_a_phase_2_run_hashes_the_weights_of_the_library_it_reads(tmp_path):
    """A library retrained in place (under other skill rewards, say) does not pass for the one a finished
    GIM-MORL run read; a method that reads no library keeps its hash."""
    from gim.morl.protocol import _hash_of_run

    cfg = compose(["method=gim_morl", f"skills={tmp_path / 'lib'}"])
    _, folder = _library(tmp_path, seed=0)
    first = _hash_of_run(cfg, SkillLibrary.load(folder))
    _, folder = _library(tmp_path, seed=1)  # the same path, other weights
    assert _hash_of_run(cfg, SkillLibrary.load(folder)) != first
    _, folder = _library(tmp_path, seed=0)
    assert _hash_of_run(cfg, SkillLibrary.load(folder)) == first
    assert _hash_of_run(cfg) == _hash_of_run(cfg, None) != first
