"""A user's mistake, anywhere in the CLI, is one line on stderr, exit code 2, and nothing half-written."""

import json

import pytest

from conftest import constant_library, run_cli

run = run_cli


def _records(root, *, episodes_csv=None, summary=None):
    """A records folder with one GIM-MORL run (for the report's bad inputs)."""
    d = root / "morl" / "ts" / "stationary" / "gim_morl" / "seed0"
    d.mkdir(parents=True)
    (d / "summary.json").write_text(
        summary
        if summary is not None
        else json.dumps(
            {
                "method": "gim_morl",
                "scenario": "ts",
                "group": "stationary",
                "seed": 0,
                "median_scalarised": [0.0] * 10,
                "mean_vector_returns": [[0.0, 0.0]] * 10,
                "test_preferences": [[0.5, 0.5]] * 10,
            }
        )
    )
    if episodes_csv is not None:
        (d / "episodes.csv").write_text(episodes_csv)
    return root


CASES = [
    # (id, argv (RUNS/LIB/REC/FILE are filled in), the stderr line's start)
    ("unknown benchmark", ["bench", "updat"], "gim: error: no benchmark 'updat'; choose one of env, update, batched"),
    ("negative seed", ["morl", "run", "seed=-1"], "gim: error: seed must be a non-negative integer (got -1)"),
    ("unwritable runs_dir", ["skills", "train", "runs_dir=/proc/forbidden"], "gim: error: runs_dir /proc/forbidden"),
    ("unwritable --out", ["envs", "show", "--out", "/proc/nope"], "gim: error: --out /proc/nope cannot be written"),
    ("runs_dir is a file", ["morl", "run", "method=ols", "runs_dir=FILE"], "gim: error: runs_dir FILE cannot be used"),
    ("zero test episodes", ["morl", "run", "protocol.test_episodes=0"], "gim: error: protocol.test_episodes must be"),
    ("negative training", ["morl", "run", "protocol.train_episodes=-3"], "gim: error: protocol.train_episodes must"),
    ("zero cycles", ["skills", "train", "skill_learning.cycles=0"], "gim: error: skill_learning.cycles must be at"),
    ("zero seeds", ["reproduce", "budget.seeds=0"], "gim: error: budget.seeds must be at least 1 (got 0)"),
    ("layouts never move", ["morl", "run", "env.nonstationary.every_episodes=0"], "gim: error: env.nonstationary"),
    ("fraction above 1", ["envs", "show", "env.nonstationary.fraction=1.5"], "gim: error: env.nonstationary.fraction"),
    ("explorer step 0", ["morl", "run", "method=ols", "protocol.preference_step=0"], "gim: error: protocol.preference"),
    ("too few blocks", ["morl", "run", "method=ols", "protocol.train_episodes=5"], "gim: error: 5 training blocks"),
    ("unknown method", ["morl", "run", "method=nsga"], "gim: error: unknown method 'nsga'; valid choices:"),
    ("unknown scenario", ["morl", "run", "scenario=foo"], "gim: error: unknown scenario 'foo'; valid choices:"),
    ("unknown sampler", ["skills", "train", "sampler=curious"], "gim: error: unknown sampler 'curious'"),
    ("unknown budget", ["morl", "run", "budget=huge"], "gim: error: unknown budget 'huge'"),
    ("unknown key", ["morl", "run", "seeed=3"], "gim: error: unknown config key 'seeed'; did you mean 'seed'?"),
    ("wrong type", ["skills", "train", "seed=abc"], "gim: error: bad value 'abc' for seed: expected integer"),
    ("not key=value", ["morl", "run", "seed"], "gim: error: malformed override 'seed'"),
    ("no such library", ["morl", "run", "skills=/nonexistent/lib"], "gim: error:"),
    (
        "library of another format",
        ["morl", "run", "skills=LIB", "env.camera.format=image"],
        "gim: error: skill library",
    ),
    ("no GPU", ["morl", "run", "method=ols", "compute.device=cuda"], "gim: error: compute.device=cuda but torch"),
    ("--compare empty", ["report", "--runs", "REC", "--compare", ","], "gim: error: --compare is empty"),
    ("--compare unknown", ["report", "--runs", "REC", "--compare", "nsga"], "gim: error: unknown method 'nsga'"),
    ("--seeds malformed", ["report", "--runs", "REC", "--seeds", "0-x"], "gim: error: bad --seeds '0-x'"),
    ("empty episodes.csv", ["report", "--runs", "EMPTYCSV"], "gim: error: no usable records under EMPTYCSV: 1 refused"),
    ("truncated summary.json", ["report", "--runs", "TRUNC"], "gim: error: no usable records under TRUNC: 1 refused"),
    ("no records", ["report", "--runs", "RUNS"], "gim: error: no records at"),
    ("no MLflow store", ["report", "--experiment", "nope"], "gim: error: no MLflow experiment 'nope': there is no"),
    ("clip of an unknown kind", ["envs", "show", "--video", "RUNS/clip.avi"], "gim: error: --video RUNS/clip.avi: a"),
    ("unwritable --video", ["envs", "show", "--video", "/proc/nope/c.mp4"], "gim: error: --video folder /proc/nope"),
    (
        "clip size off the grid",
        ["envs", "show", "--video", "RUNS/c.gif", "--size", "250"],
        "gim: error: --size must be a",
    ),
    ("no run to show", ["morl", "show", "RUNS/morl/ts/stationary/ols/seed0"], "gim: error: no run folder at RUNS"),
    ("a run without policies", ["morl", "show", "REC/morl/ts/stationary/gim_morl/seed0"], "gim: error: REC/morl"),
    ("malformed preference", ["morl", "show", "REC", "preference=0.3,x"], "gim: error: malformed preference '0.3,x'"),
    ("skill clips unwritable", ["skills", "show", "LIB", "--video", "/proc/nope"], "gim: error: --video /proc/nope"),
    (
        "--seeds descending",
        ["report", "--runs", "REC", "--seeds", "9-0"],
        "gim: error: bad --seeds '9-0': a range runs",
    ),
    ("a check on too few poses", ["skills", "check", "LIB", "--poses", "3"], "gim: error: --poses must be at least 12"),
    ("a check of no steps", ["skills", "check", "LIB", "--steps", "0"], "gim: error: --steps must be at least 1"),
    ("a check of no library", ["skills", "check", "RUNS/nolib"], "gim: error: no skill library at"),
    (
        "value estimates eat the block",
        ["morl", "run", "protocol.eval_episodes=1"],
        "gim: error: protocol.eval_episodes=1 leaves no learning episode in a block of 1",
    ),
    (
        "negative value estimates",
        ["morl", "run", "protocol.eval_episodes=-1"],
        "gim: error: protocol.eval_episodes must",
    ),
    (
        "layouts move every 0 blocks",
        ["morl", "run", "protocol.blocks_between_moves=0"],
        "gim: error: protocol.blocks_between_moves must be at least 1",
    ),
    (
        "unknown skill line",
        ["morl", "run", "method.skill_order=random"],
        "gim: error: bad value 'random' for method.sk",
    ),
    (
        "unknown HDDPG critic",
        ["morl", "run", "method.critic=discrete"],
        "gim: error: bad value 'discrete' for method.c",
    ),
    (
        "acting by a continuous critic",
        ["morl", "run", "method.critic=continuous", "method.acting=critic"],
        "gim: error: method.acting=critic needs the critic over the skills (method.critic=skills)",
    ),
    # every numeric key has a range (gim/ranges.py), checked before anything runs
    ("control period 0", ["morl", "run", "env.sim.control_period=0"], "gim: error: env.sim.control_period must be "),
    (
        "control period nan",
        ["morl", "run", "env.sim.control_period=nan"],
        "gim: error: env.sim.control_period must be ",
    ),
    (
        "batch of 0",
        ["morl", "run", "method.ddpg.batch_size=0"],
        "gim: error: method.ddpg.batch_size must be at least 1",
    ),
    (
        "negative lr",
        ["morl", "run", "method.ddpg.learning_rate=-1"],
        "gim: error: method.ddpg.learning_rate must be pos",
    ),
    ("empty runs_dir", ["morl", "run", "runs_dir="], "gim: error: runs_dir must not be empty"),
    (
        "tau 0",
        ["morl", "run", "method=ols", "method.ddpg.tau=0"],
        "gim: error: method.ddpg.tau must be in (0, 1] (got 0)",
    ),
    (
        "gamma above 1",
        ["skills", "train", "skill_learning.ddpg.gamma=1.5"],
        "gim: error: skill_learning.ddpg.gamma must",
    ),
    (
        "a layer of 0 units",
        ["morl", "run", "method.ddpg.net_arch=[400,0]"],
        "gim: error: method.ddpg.net_arch (each el",
    ),
    (
        "probability 2",
        ["morl", "run", "scenario=rg", "scenario.attack_probability=2"],
        "gim: error: scenario.attack_probability must be in [0, 1] (got 2)",
    ),
    ("camera of 0 pixels", ["envs", "show", "env.camera.size=0"], "gim: error: env.camera.size must be at least 1"),
    ("sampler lr inf", ["skills", "train", "sampler.lr=inf"], "gim: error: sampler.lr must be finite (got inf)"),
    (
        "dropout 1",
        ["morl", "run", "method.explorer.dropout=1"],
        "gim: error: method.explorer.dropout must be in [0, 1)",
    ),
    (
        "negative noise",
        ["morl", "run", "method.ddpg.ou_sigma=-0.1"],
        "gim: error: method.ddpg.ou_sigma must be at least",
    ),
    ("fov 180", ["envs", "show", "env.camera.fov_deg=180"], "gim: error: env.camera.fov_deg must be in (0, 180)"),
    (
        "a fire that rewards",
        ["morl", "run", "scenario=sar", "scenario.fire_penalty=5"],
        "gim: error: scenario.fire_penalty must be at most 0",
    ),
    (
        "a preference outside [0, 1]",
        ["morl", "run", "protocol.test_preferences=[[1.5,-0.5]]"],
        "gim: error: protocol.test_preferences (each element) must be in [0, 1] (got 1.5)",
    ),
    (
        "negative victims",
        ["morl", "run", "scenario=sar", "scenario.victims=-1"],
        "gim: error: scenario.victims must be",
    ),
    ("skills of 0 steps", ["morl", "run", "method.skill_steps=0"], "gim: error: method.skill_steps must be at least 1"),
    (
        "a drift test that never fires",
        ["morl", "run", "method=gim_morl_drift", "method.drift.adwin_delta=0"],
        "gim: error: method.drift.adwin_delta must be in (0, 1]",
    ),
    ("Q discount 1", ["skills", "train", "sampler.q_gamma=1"], "gim: error: sampler.q_gamma must be in [0, 1)"),
    ("skill buffer 0", ["skills", "train", "skill_learning.ddpg.buffer_size=0"], "gim: error: skill_learning.ddpg.buf"),
    ("negative arena", ["envs", "show", "env.arena.size=-6"], "gim: error: env.arena.size must be positive (got -6)"),
    ("no motor force", ["morl", "run", "env.robot.f_max=0"], "gim: error: env.robot.f_max must be positive (got 0)"),
    (
        "infinite wheels",
        ["envs", "show", "env.robot.wheel_speed_max=inf"],
        "gim: error: env.robot.wheel_speed_max must",
    ),
    ("sub-steps 0", ["morl", "run", "env.sim.substeps=0"], "gim: error: env.sim.substeps must be at least 1 (got 0)"),
    # a sweep checks every job before the first runs
    (
        "a sweep with a bad middle library",
        ["morl", "run", "-m", "method=gim_morl", "skills=LIB,RUNS/nolib,LIB"],
        "gim: error: no skill library at RUNS/nolib",
    ),
    (
        "a sweep with a bad middle budget",
        ["morl", "run", "-m", "method=ols", "protocol.train_episodes=6,5,6"],
        "gim: error: 5 training blocks",
    ),
    (
        "an unknown launcher",
        ["morl", "run", "-m", "method=random_actions", "seed=0,1", "hydra/launcher=nope"],
        "gim: error: unknown launcher 'nope'; valid choices: basic, cluster, joblib",
    ),
    ("a sweep's bad seed", ["morl", "run", "-m", "method=random_actions", "seed=0,-1"], "gim: error: seed must be a"),
    (
        "a reference point of the wrong length",
        ["morl", "run", "method=random_actions", "scenario.hv_reference=[0.0]"],
        "gim: error: scenario.hv_reference has 1 values for ts's 2 objectives",
    ),
    (
        "the pre-tanh bound in phase 2",
        ["morl", "run", "method=tlo", "method.ddpg.pre_tanh_penalty=0.01"],
        "gim: error: method.ddpg.pre_tanh_penalty=0.01: the pre-tanh bound is phase 1's",
    ),
    (
        "the pre-tanh bound on SB3's own update",
        ["skills", "train", "compute.lean_update=false"],
        "gim: error: skill_learning.ddpg.pre_tanh_penalty=0.01 needs the lean update",
    ),
    (
        "the removed update-rate key",
        ["morl", "run", "budget.atomic_train_freq=5"],
        "gim: error: unknown config key 'budget.atomic_train_freq'",
    ),
]


@pytest.mark.parametrize("case, argv, message", CASES, ids=[c[0] for c in CASES])
def test_a_bad_input_is_one_line_exit_code_2_and_nothing_written(monkeypatch, capsys, tmp_path, case, argv, message):
    import torch

    if case == "no GPU" and torch.cuda.is_available():
        pytest.skip("a GPU is here")
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/store/mlflow.db")
    runs = tmp_path / "runs"
    fill = {"RUNS": str(runs), "FILE": str(tmp_path / "a-file")}
    (tmp_path / "a-file").write_text("not a folder")
    if any(t in a for a in argv for t in ("LIB", "REC", "EMPTYCSV", "TRUNC")):
        constant_library(tmp_path)
        fill["LIB"] = str(tmp_path / "lib")
        fill["REC"] = str(_records(tmp_path / "rec"))
        fill["EMPTYCSV"] = str(_records(tmp_path / "emptycsv", episodes_csv=""))
        fill["TRUNC"] = str(_records(tmp_path / "trunc", summary='{"method": "gim_mo'))
    args = []
    for a in argv:
        for token, value in fill.items():
            a = a.replace(token, value)
        args.append(a)
    if not any(a.startswith("runs_dir=") for a in args) and args[0] != "report":
        args.append(f"runs_dir={runs}")
    if args[0] == "report":
        args += ["--out", str(tmp_path / "out"), f"runs_dir={runs}"]
    if args[:2] == ["envs", "show"] and "--out" not in args:
        args += ["--out", str(tmp_path / "show")]
    code, out, err = run(monkeypatch, capsys, *args)
    lines = err.strip().splitlines()
    assert code == 2, (out, err)
    for token in ("FILE", "RUNS", "REC", "EMPTYCSV", "TRUNC"):
        message = message.replace(token, fill.get(token, token))
    assert len(lines) == 1 and lines[0].startswith(message), lines
    assert "Traceback" not in err
    assert not runs.exists() and not (tmp_path / "out").exists() and not (tmp_path / "show").exists()


def test_every_numeric_key_of_every_config_has_a_range():
    """A new numeric key without a range in gim/ranges.py fails here (every method, scenario, budget, sampler)."""
    from omegaconf import OmegaConf

    from gim.config import compose
    from gim.envs.scenarios import scenarios
    from gim.morl.methods import methods
    from gim.ranges import numeric_leaves, range_of

    seen, missing = set(), set()
    combos = [[f"method={m}", f"scenario={s}"] for m in methods() for s in [*scenarios(), "arena"]]
    combos += [[f"budget={b}"] for b in ("smoke", "default", "long", "paper")]
    combos += [[f"sampler={s}"] for s in ("gime", "random")]
    for overrides in combos:
        for key, _ in numeric_leaves(OmegaConf.to_container(compose(overrides), resolve=True)):
            seen.add(key)
            if range_of(key) is None:
                missing.add(key)
    assert not missing
    assert {"method.ddpg.learning_rate", "env.sim.control_period", "scenario.victims", "seed"} <= seen


def test_a_range_refusal_names_the_key_and_the_value():
    from gim.errors import UserError
    from gim.ranges import check_ranges

    check_ranges({"method": {"ddpg": {"tau": 1.0, "net_arch": [4, 4]}}, "flag": True})  # in range; bools skipped
    with pytest.raises(UserError, match=r"^method\.ddpg\.tau must be in \(0, 1\] \(got 1\.5\)$"):
        check_ranges({"method": {"ddpg": {"tau": 1.5}}})
    with pytest.raises(UserError, match=r"^extra\.key must be finite \(got nan\)$"):
        check_ranges({"extra": {"key": float("nan")}})  # no range known: finite is still required


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda m: m.update(skills=m["skills"][:3]), "its skill list does not match its checksum"),
        (lambda m: m.update(skills=[]), "its skill list does not match its checksum"),
        (
            lambda m: m.update(skills=m["skills"][:3], skills_sha256=skills_checksum_of(m["skills"][:3])),
            "lacks turn_left, quick_forward",
        ),
        (
            lambda m: m.update(skills=[*m["skills"], "move_forward"], skills_sha256=None),
            "lists move_forward more than once",
        ),
        (lambda m: (m.update(skills=[*m["skills"][:9], "fly"]), m.pop("skills_sha256")), "lists unknown skills fly"),
    ],
    ids=["3 of 10, checksum kept", "no skills", "3 of 10, checksum redone", "a skill twice", "an unknown skill"],
)
def test_a_library_whose_skill_list_was_edited_is_refused(tmp_path, edit, message):
    from gim.errors import UserError
    from gim.skills.library import MANIFEST, SkillLibrary

    constant_library(tmp_path)
    path = tmp_path / "lib" / MANIFEST
    manifest = json.loads(path.read_text())
    edit(manifest)
    if manifest.get("skills_sha256", "") is None:
        manifest["skills_sha256"] = skills_checksum_of(manifest["skills"])
    path.write_text(json.dumps(manifest))
    with pytest.raises(UserError, match=message):
        SkillLibrary.load(tmp_path / "lib")


def skills_checksum_of(names):
    from gim.skills.library import skills_checksum

    return skills_checksum(list(names))


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace("episode_steps: 150", "episode_steps: abc"), "bad config .*episode_steps"),
        (lambda t: t.replace("seed: 0", "seed: -3", 1), "seed must be a non-negative integer"),
        (lambda t: t.replace("  tau: 0.005", "  tau: 7.0", 1), "method.ddpg.tau must be in"),
        (lambda t: t.replace("name: im_morl", "name: nsga", 1), "unknown method 'nsga'"),
    ],
    ids=["a word for a count", "a negative seed", "tau 7", "an unknown method"],
)
def test_a_run_folders_config_is_read_through_the_clis_schema(tmp_path, edit, message):
    from omegaconf import OmegaConf

    from gim.config import compose, load_saved_config
    from gim.errors import UserError

    path = tmp_path / "config.yaml"
    text = OmegaConf.to_yaml(compose(["method=im_morl"]))
    path.write_text(text)
    assert load_saved_config(path).method.ddpg.tau == 0.005  # as written, it loads
    path.write_text(edit(text))
    with pytest.raises(UserError, match=message):
        load_saved_config(path)


def test_a_run_folders_config_from_an_older_commit_loads_without_the_keys_the_schema_dropped(tmp_path, capsys):
    from omegaconf import OmegaConf

    from gim.config import compose, load_saved_config

    path = tmp_path / "config.yaml"
    path.write_text(OmegaConf.to_yaml(compose(["method=im_morl"])) + "surprise: 1\n")
    cfg = load_saved_config(path)
    assert "surprise" not in cfg and cfg.method.name == "im_morl"
    assert capsys.readouterr().err.strip() == f"{path}: keys the current schema lacks, left out: surprise"
