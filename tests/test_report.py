"""`gim report` on a tiny synthetic record set."""

import json
import os
import subprocess

import numpy as np
import pytest

from gim.config import PAPER_TEST_PREFERENCES
from gim.skills.rewards import SKILL_NAMES

from conftest import GIM_CLI

PREFS = PAPER_TEST_PREFERENCES  # synthetic records carry the paper's ten test preferences


def _write_records(root, methods=("gim_morl", "im_morl"), seeds=range(6)):
    rng = np.random.default_rng(0)
    for sampler, bonus in (("gime", 0.2), ("random", 0.0)):
        for s in seeds:
            d = root / "skills" / sampler / f"seed{s}"
            d.mkdir(parents=True)
            success = {k: float(np.clip(0.5 + bonus + rng.normal(0, 0.05), 0, 1)) for k in SKILL_NAMES}
            expl = {k: 0.1 for k in SKILL_NAMES}
            (d / "metrics.json").write_text(json.dumps({"success": success, "exploration": expl}))
    for group in ("stationary", "nonstationary"):
        for scen in ("sar", "ts", "rg"):
            for m in methods:
                for s in seeds:
                    d = root / "morl" / scen / group / m / f"seed{s}"
                    d.mkdir(parents=True)
                    base = 10.0 if m == "gim_morl" else 5.0
                    med = (base + rng.normal(0, 0.5, 10)).tolist()
                    pts = (np.array([[base, -10.0]] * 10) + rng.normal(0, 0.5, (10, 2))).tolist()
                    (d / "summary.json").write_text(
                        json.dumps(
                            {
                                "method": m,
                                "scenario": scen,
                                "group": group,
                                "seed": s,
                                "budget": "smoke",
                                "test_preferences": PREFS,
                                "median_scalarised": med,
                                "mean_vector_returns": pts,
                                "sum_of_median_rewards": float(np.sum(med)),
                            }
                        )
                    )


def _report(tmp_path, runs, *extra):
    env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp_path}/mlflow.db")
    return subprocess.run(
        [
            *GIM_CLI,
            "report",
            "--runs",
            str(runs),
            "--out",
            str(tmp_path / "out"),
            f"runs_dir={tmp_path}",
            *extra,
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


def test_report_writes_both_files_with_every_figure_and_table(tmp_path):
    runs = tmp_path / "records"
    _write_records(runs)
    out = _report(tmp_path, runs, "--compare", "ols,im-morl")
    assert out.returncode == 0, out.stderr
    html = (tmp_path / "out" / "report.html").read_text()
    md = (tmp_path / "out" / "report.md").read_text()
    assert html.count("data:image/png;base64,") == 6  # 2 skill boxplots, 2 median-reward, 2 hypervolume
    for name in (
        "skills_success",
        "skills_exploration",
        "median_stationary",
        "median_nonstationary",
        "hv_stationary",
        "hv_nonstationary",
    ):
        assert (tmp_path / "out" / "figures" / f"{name}.png").stat().st_size > 1000
        assert f"figures/{name}.png" in md
    assert "## Paper vs this run" in md and "| the paper's claim | this run | verdict |" in md
    assert "- budget: smoke" in md and "- seeds: 0, 1, 2, 3, 4, 5 (6 runs)" in md
    # the missing method is named for every scenario and group
    assert md.count("OLS on ") == 6 and "OLS on SAR (stationary): missing seeds [0, 1, 2, 3, 4, 5]" in md
    # GIM-MORL is 10 against IM-MORL's 5 on every seed: the paired test reaches 2/2**6 before Holm
    # (a method without runs takes no part in the Holm correction)
    sar = next(line for line in md.splitlines() if line.startswith("| SAR | IM-MORL |"))
    assert sar.split(" | ")[4] == "0.031" and sar.split(" | ")[6] == "0.031"
    assert "reproduced | GIME outperforms random sampling on every skill" not in md
    assert "| GIME outperforms random sampling on every skill | GIME higher on 10 of 10 skills | reproduced |" in md
    assert "wrote" in out.stdout and "missing: OLS on SAR (stationary)" in out.stdout


def test_report_on_an_empty_folder_is_one_line_exit_2(tmp_path):
    (tmp_path / "empty").mkdir()
    out = _report(tmp_path, tmp_path / "empty")
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        f"gim: error: no records under {tmp_path / 'empty'}: run 'gim skills train' and 'gim morl run' "
        "(or make reproduce) first"
    ]


def test_report_on_an_unreadable_record_is_one_line_exit_2(tmp_path):
    runs = tmp_path / "records"
    _write_records(runs, methods=("gim_morl",), seeds=range(1))
    bad = runs / "morl" / "ts" / "stationary" / "gim_morl" / "seed0" / "summary.json"
    bad.write_text("{not json")
    out = _report(tmp_path, runs)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gim: error: unreadable record {bad}:")


@pytest.mark.parametrize("name", ["nsga"])
def test_report_rejects_an_unknown_compared_method(tmp_path, name):
    out = _report(tmp_path, tmp_path, "--compare", name)
    assert out.returncode == 2
    assert (
        out.stderr.strip()
        == f"gim: error: unknown method '{name}' in --compare; valid: ols, tlo, im-morl, random-skills"
    )


def test_random_skills_is_compared_but_kept_out_of_the_papers_claims(tmp_path):
    runs = tmp_path / "records"
    _write_records(runs, methods=("gim_morl", "im_morl", "random_skills"))
    out = _report(tmp_path, runs, "--compare", "im-morl,random-skills")
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "out" / "report.md").read_text()
    assert md.count("| TS | random skills | ") == 2  # its own rows in both groups' tables
    check = "(project check, not the paper's) stationary TS: GIM-MORL above random skill picking"
    row = next(line for line in md.splitlines() if check in line)
    assert "higher on 6 of 6 seeds" in row and "equal on" not in row and row.endswith("| reproduced |")
    assert "(project check, not the paper's) non-stationary TS: GIM-MORL above random skill picking" in md
    # the paper's "GIM-MORL significantly best" claims count the paper's methods only
    assert "GIM-MORL higher on SAR, TS, RG" in md
