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
    ("empty episodes.csv", ["report", "--runs", "EMPTYCSV"], "gim: error: unreadable record"),
    ("truncated summary.json", ["report", "--runs", "TRUNC"], "gim: error: unreadable record"),
    ("no records", ["report", "--runs", "RUNS"], "gim: error: no records at"),
    ("no MLflow store", ["report", "--experiment", "nope"], "gim: error: no MLflow experiment 'nope': there is no"),
    ("clip of an unknown kind", ["envs", "show", "--video", "RUNS/clip.avi"], "gim: error: --video RUNS/clip.avi: a"),
    ("unwritable --video", ["envs", "show", "--video", "/proc/nope/c.mp4"], "gim: error: --video folder /proc/nope"),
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
    for token in ("FILE", "RUNS", "REC"):
        message = message.replace(token, fill.get(token, token))
    assert len(lines) == 1 and lines[0].startswith(message), lines
    assert "Traceback" not in err
    assert not runs.exists() and not (tmp_path / "out").exists() and not (tmp_path / "show").exists()
