"""`gim report` on a tiny synthetic record set."""

import json
import os
import subprocess

import numpy as np
import pandas as pd
import pytest

from gim.config import PAPER_TEST_PREFERENCES
from gim.skills.rewards import SKILL_NAMES

from conftest import GIM_CLI, gim_in_process

PREFS = PAPER_TEST_PREFERENCES  # synthetic records carry the paper's ten test preferences


def _write_records(
    root,
    methods=("gim_morl", "im_morl"),
    seeds=range(6),
    base=None,
    curves=False,
    groups=("stationary", "nonstationary"),
):
    """Synthetic records; ``base``: each method's level (default GIM-MORL 10, the rest 5); ``curves``: also the
    tables learning curves are drawn from (``cycles.csv``, ``episodes.csv``)."""
    rng = np.random.default_rng(0)
    base = base or {}
    for sampler, bonus in (("gime", 0.2), ("random", 0.0)):
        for s in seeds:
            d = root / "skills" / sampler / f"seed{s}"
            d.mkdir(parents=True)
            success = {k: float(np.clip(0.5 + bonus + rng.normal(0, 0.05), 0, 1)) for k in SKILL_NAMES}
            expl = {k: 0.1 for k in SKILL_NAMES}
            (d / "metrics.json").write_text(json.dumps({"success": success, "exploration": expl}))
            if curves:
                rows = [
                    {"cycle": c, "skill": c % 10, **{f"success/{k}": min(1, 0.1 * c) for k in SKILL_NAMES}}
                    for c in range(4)
                ]
                pd.DataFrame(rows).to_csv(d / "cycles.csv", index=False)
    for group in groups:
        for scen in ("sar", "ts", "rg"):
            for m in methods:
                for s in seeds:
                    d = root / "morl" / scen / group / m / f"seed{s}"
                    d.mkdir(parents=True)
                    level = base.get(m, 10.0 if m == "gim_morl" else 5.0)
                    med = (level + rng.normal(0, 0.5, 10)).tolist()
                    pts = (np.array([[level, -10.0]] * 10) + rng.normal(0, 0.5, (10, 2))).tolist()
                    if curves:
                        train = pd.DataFrame({"phase": "train", "block": 0, "scalarised": np.linspace(0, level, 12)})
                        train.to_csv(d / "episodes.csv", index=False)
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


def _report(tmp_path, runs, *extra, process=False):
    """``gim report --runs RUNS --out TMP/out`` against TMP's own MLflow store: in this process, or with
    ``process`` as a subprocess (the tests of its error line and exit code)."""
    args = ["report", "--runs", str(runs), "--out", str(tmp_path / "out"), f"runs_dir={tmp_path}", *extra]
    env = {"MLFLOW_TRACKING_URI": f"sqlite:///{tmp_path}/mlflow.db"}
    if not process:
        return gim_in_process(*args, env=env)
    return subprocess.run([*GIM_CLI, *args], capture_output=True, text=True, env=dict(os.environ, **env), timeout=300)


def test_report_writes_both_files_with_every_figure_and_table(tmp_path):
    runs = tmp_path / "records"
    _write_records(runs, curves=True)
    out = _report(tmp_path, runs, "--compare", "ols,im-morl")
    assert out.returncode == 0, out.stderr
    html = (tmp_path / "out" / "report.html").read_text()
    md = (tmp_path / "out" / "report.md").read_text()
    names = [
        "skills_success",
        "skills_exploration",
        "skills_curves",
        "median_stationary",
        "median_nonstationary",
        "hv_stationary",
        "hv_nonstationary",
        "train_stationary",
        "train_nonstationary",
    ]
    assert html.count("data:image/png;base64,") == len(names)  # markdown-it's HTML with every figure inlined
    assert "<table>" in html and "<h2>Paper vs this run</h2>" in html
    for name in names:
        assert (tmp_path / "out" / "figures" / f"{name}.png").stat().st_size > 1000
        assert f"figures/{name}.png" in md
    assert "## Paper vs this run" in md and "| the paper's claim | this run | verdict | why |" in md
    assert "- budget: smoke" in md and "- seeds: 0, 1, 2, 3, 4, 5 (6 runs)" in md
    # the missing method is named for every scenario and group
    assert md.count("OLS on ") == 6 and "OLS on SAR (stationary): missing seeds [0, 1, 2, 3, 4, 5]" in md
    # GIM-MORL is 10 against IM-MORL's 5 on every seed: 2/2**6 = 0.031; a method without runs takes no part in
    # the Holm family, and the attainable p beside it is the same
    sar = next(line for line in md.splitlines() if line.startswith("| SAR | IM-MORL |"))
    assert sar.split(" | ")[4] == "0.031 (0.031)"
    # no floors: no method can be said to have learned, so every phase-2 comparison is untestable
    assert "No floor runs" in md
    verdicts = [
        line.split(" | ")[2] for line in md.split("## Paper vs this run")[1].splitlines() if line.startswith("| ")
    ]
    assert "untestable" in verdicts
    # phase 1 needs significance on every skill: 6 seeds reach 2/64 per skill, 10 x that with Holm over the skills
    assert (
        "| GIME outperforms random sampling on every skill | GIME higher on 10 of 10 skills (0 tied at 1.00) | "
        "untestable | attainable Holm p 0.312 >= 0.05 on " in md
    )
    assert "wrote" in out.stdout and "missing: OLS on SAR (stationary)" in out.stdout
    assert md.count("| SAR: method | seeds | victim | fire |") == 2  # the objectives, once per group
    assert md.count("| SAR: method | seeds | preference response (lowest to highest seed) |") == 2


def test_a_scenario_without_runs_is_one_missing_row():
    from gim.evaluation.report import missing_runs
    from gim.evaluation.sections import ceiling_table, scenario_table

    # a view holding only TS (the long-budget runs): SAR and RG are named missing once each, not once per method
    df = pd.DataFrame(
        {
            "method": ["gim_morl", "gim_morl"],
            "scenario": ["ts", "ts"],
            "group": ["stationary"] * 2,
            "sum_median": [-100.0, -50.0],
            "hv": [0.25, 0.75],
        }
    )
    stats = {("stationary", "ts"): {"sum_median": {}, "hv": {}, "range": 900.0}}
    md = scenario_table(df, "stationary", ["gim_morl", "ols"], stats, [])
    assert [line for line in md if line.startswith("| SAR")] == [
        "| SAR | no runs of any method | missing | missing |" + " |" * 8
    ]
    assert [line for line in md if line.startswith("| RG")] == [
        "| RG | no runs of any method | missing | missing |" + " |" * 8
    ]
    ts = [line for line in md if line.startswith("| TS")]
    assert ts[0].startswith("| TS | GIM-MORL | -75.00 ± 35.36 | 0.500 ± 0.354 |")
    assert ts[1] == "| TS | OLS | missing | missing |" + " |" * 8  # one method missing in a scenario with runs
    # the missing list: one line per scenario and group without runs; per method and seed where there are runs
    part = pd.concat([df, pd.DataFrame({"method": ["random_actions"], "scenario": ["ts"], "group": ["stationary"],
                                        "seed": [0], "sum_median": [-800.0], "hv": [0.0]})])  # fmt: skip
    part["seed"] = [0, 1, 0]
    assert missing_runs(part, ["gim_morl", "ols", "random_actions"], [0, 1]) == [
        "SAR (stationary): no runs of any method",
        "OLS on TS (stationary): missing seeds [0, 1]",
        "random actions on TS (stationary): missing seeds [1]",
        "RG (stationary): no runs of any method",
        "SAR (nonstationary): no runs of any method",
        "TS (nonstationary): no runs of any method",
        "RG (nonstationary): no runs of any method",
    ]
    # the ceiling table: the same one line where nothing ran, "no oracle runs" where only the oracle is absent
    ceiling = ceiling_table(df, "stationary", ["gim_morl"], [], ["oracle"])
    assert "| SAR | no runs of any method | | | | |" in ceiling and "| TS | (no oracle runs) | | | | |" in ceiling


def test_the_objective_table_by_hand():
    from gim.evaluation.sections import objective_table

    # two GIM-MORL seeds on SAR with two test preferences each: per-run means (3, -1) and (1, -5)
    df = pd.DataFrame(
        {
            "method": ["gim_morl", "gim_morl", "im_morl"],
            "scenario": ["sar"] * 3,
            "group": ["stationary"] * 3,
            "points": [np.array([[4.0, 0.0], [2.0, -2.0]]), np.array([[1.0, -4.0], [1.0, -6.0]]), np.zeros((2, 2))],
        }
    )
    md = objective_table(df, "stationary", ["gim_morl", "ols", "im_morl"])
    assert "| SAR: method | seeds | victim | fire |" in md
    assert "| GIM-MORL | 2 | 2.00 (1.00 to 3.00) | -3.00 (-5.00 to -1.00) |" in md
    assert "| IM-MORL | 1 | 0.00 (0.00 to 0.00) | 0.00 (0.00 to 0.00) |" in md
    assert not any(line.startswith("| OLS") for line in md)  # no runs, no row
    assert objective_table(df, "nonstationary", ["gim_morl"]) == []
    assert objective_table(df, "stationary", ["ols"]) == []  # runs in the group, none of these methods: no text


def test_the_preference_response_by_hand():
    from gim.evaluation.sections import preference_table
    from gim.metrics import preference_response

    w = np.array([[0.2, 0.8], [0.5, 0.5], [0.8, 0.2]])
    follows = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])  # more of each objective as its weight grows: 1, 1
    against = np.array([[1.0, 1.0], [1.0, 2.0], [1.0, 3.0]])  # objective 1 constant: 0; objective 2 against: -1
    shuffled = np.array([[3.0, 5.0], [1.0, 5.0], [2.0, 5.0]])  # ranks 3, 1, 2 against 1, 2, 3: rho -0.5; then 0
    assert preference_response(w, follows) == pytest.approx(1.0)
    assert preference_response(w, against) == pytest.approx(-0.5)
    assert preference_response(w, shuffled) == pytest.approx(-0.25)
    with pytest.raises(ValueError, match="differ in shape"):
        preference_response(w, follows[:2])
    df = pd.DataFrame(
        {
            "method": ["gim_morl", "gim_morl", "oracle", "ols"],
            "seed": [0, 1, 0, 3],
            "scenario": ["ts"] * 4,
            "group": ["stationary"] * 4,
            "points": [follows, against, follows, follows],
            "preferences": [w, w, w, np.zeros((0, 2))],  # OLS's record has no preferences: no row
        }
    )
    md = preference_table(df, "stationary", ["gim_morl", "ols", "oracle"])
    assert "| TS: method | seeds | preference response (lowest to highest seed) | seeds above 0 | signed-rank p |" in md
    # responses 1 and -0.5: mean 0.25; signed ranks 2 (+) and 1 (-), T+ = 2 of {0, 1, 2, 3}: p = 2 x 2/4 = 1
    assert "| GIM-MORL | 2 | 0.25 (-0.50 to 1.00) | 1 | 1.000 |" in md
    assert "| oracle | 1 | 1.00 (1.00 to 1.00) | 1 | 1.000 |" in md
    assert not any(line.startswith("| OLS") for line in md)
    assert "Left out, their records holding no test preference per test return: OLS seed 3." in md
    assert preference_table(df, "nonstationary", ["gim_morl"]) == []


def test_a_group_without_runs_draws_nothing_and_the_figures_are_not_mostly_blank(tmp_path):
    from PIL import Image

    runs = tmp_path / "records"
    _write_records(runs, groups=("stationary",))
    out = _report(tmp_path, runs, "--compare", "im-morl")
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "out" / "report.md").read_text()
    figs = tmp_path / "out" / "figures"
    assert "No runs in the non-stationary group: no figures." in md
    assert not list(figs.glob("*_nonstationary.png")) and "nonstationary.png" not in md
    for name in ("hv_stationary", "median_stationary"):
        grey = np.asarray(Image.open(figs / f"{name}.png").convert("L"))
        height, width = grey.shape
        assert height < 1.5 * width, (name, grey.shape)  # no tall strip of white space below the plot
        assert (grey < 245).mean() > 0.04, name  # drawn on, not mostly blank


def test_training_curves_draw_only_the_scenarios_with_curves_in_the_group():
    import io

    from PIL import Image

    from gim.evaluation.figures import training_curves_figure

    rows = [
        {"method": "gim_morl", "scenario": scen, "group": "stationary", "seed": seed, "episode": e, "ret": e - seed}
        for scen in ("sar", "ts")
        for seed in range(3)
        for e in range(20)
    ]
    # RG has curves only in the other group: its panel is not drawn in this one
    rows += [{**r, "scenario": "rg", "group": "nonstationary"} for r in rows[:20]]
    labels = {"gim_morl": "GIM-MORL"}
    two = Image.open(io.BytesIO(training_curves_figure(pd.DataFrame(rows), "stationary", ["gim_morl"], labels)))
    one = Image.open(io.BytesIO(training_curves_figure(pd.DataFrame(rows), "nonstationary", ["gim_morl"], labels)))
    # 0.6 + 4.2 in per panel at 110 dpi, cut to what is drawn: one panel is under 0.6 of two's width
    assert one.width < 0.6 * two.width and one.height == pytest.approx(two.height, rel=0.1)
    # the one panel holds GIM-MORL's curve: pixels of its line colour (#4c72b0), none in an empty frame
    rgb = np.asarray(one.convert("RGB")).astype(int)
    assert (np.abs(rgb - [76, 114, 176]).sum(axis=2) < 40).sum() > 200


def test_report_on_an_empty_folder_is_one_line_exit_2(tmp_path):
    (tmp_path / "empty").mkdir()
    out = _report(tmp_path, tmp_path / "empty", process=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        f"gim: error: no records under {tmp_path / 'empty'}: run 'gim skills train' and 'gim morl run' "
        "(or make reproduce) first"
    ]


def test_an_unreadable_record_is_refused_by_name_and_the_report_still_builds(tmp_path):
    runs = tmp_path / "records"
    _write_records(runs, methods=("gim_morl",), seeds=range(2))
    bad = runs / "morl" / "ts" / "stationary" / "gim_morl" / "seed0" / "summary.json"
    bad.write_text("{not json")
    out = _report(tmp_path, runs)
    assert out.returncode == 0, out.stderr
    assert f"  refused: {bad.parent}: Expecting property name" in out.stdout
    md = (tmp_path / "out" / "report.md").read_text()
    assert f"| {bad.parent} | Expecting property name" in md


@pytest.mark.parametrize("name", ["nsga"])
def test_report_rejects_an_unknown_compared_method(tmp_path, name):
    out = _report(tmp_path, tmp_path, "--compare", name, process=True)
    assert out.returncode == 2
    assert (
        out.stderr.strip()
        == f"gim: error: unknown method '{name}' in --compare; valid: im-morl, ols, tlo, gim-morl-drift, capql, "
        "oracle, random-actions, random-skills"
    )


def test_floors_decide_whether_a_method_learned_and_stay_out_of_the_papers_families(tmp_path):
    runs = tmp_path / "records"
    levels = {"gim_morl": 10.0, "im_morl": 5.0, "ols": 2.0, "tlo": 8.0, "random_skills": 2.0, "random_actions": 1.0}
    _write_records(runs, methods=tuple(levels), seeds=range(10), base=levels)
    out = _report(tmp_path, runs, "--compare", "ols,tlo,im-morl")
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "out" / "report.md").read_text()
    floors = md.split("## Floors: did each method learn?")[1].split("##")[0]
    ols = next(line for line in floors.splitlines() if line.startswith("| stationary | TS | OLS |"))
    assert "| **no** |" in ols  # level with random skills: it learned nothing
    tlo = next(line for line in floors.splitlines() if line.startswith("| stationary | TS | TLO |"))
    assert "| yes |" in tlo and "ahead on 10 of 10" in tlo
    # the paper's Holm family is GIM-MORL's three comparators, whatever floors there are: Holm p = 3 x 2/2**10
    ts = next(line for line in md.splitlines() if line.startswith("| TS | TLO |"))
    assert ts.split(" | ")[4] == "0.006 (0.006)"
    row = next(line for line in md.splitlines() if "non-stationary TS: GIM-MORL significantly best on median" in line)
    # OLS learned nothing but GIM-MORL did: the pair is tested, and the reason names the one that did not learn
    assert "| reproduced | Holm p <= 0.006 for every pair; OLS did not beat the floors |" in row
    check = next(line for line in md.splitlines() if "(project check, not the paper's) stationary TS: GIM-MORL" in line)
    assert check.endswith("| reproduced | Holm p 0.004 against the floors |")


def test_the_report_run_holds_the_statistics_in_mlflow(tmp_path):
    import mlflow

    from gim.evaluation.report import claim_id

    runs = tmp_path / "records"
    levels = {"gim_morl": 10.0, "im_morl": 5.0, "ols": 6.0, "tlo": 8.0, "random_skills": 2.0, "random_actions": 1.0}
    _write_records(runs, methods=tuple(levels), seeds=range(10), base=levels)
    out = _report(tmp_path, runs)
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "out" / "report.md").read_text()
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/mlflow.db")
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    m, tags = run.data.metrics, run.data.tags
    ts = next(line for line in md.splitlines() if line.startswith("| TS | TLO |") and "± " in line)
    smr = ts.split(" | ")[2]  # "mean ± sd"
    assert f"{m['nonstationary/ts/tlo/smr/mean']:.2f} ± {m['nonstationary/ts/tlo/smr/std']:.2f}" == smr or (
        f"{m['stationary/ts/tlo/smr/mean']:.2f} ± {m['stationary/ts/tlo/smr/std']:.2f}" == smr
    )
    holm_p = float(ts.split(" | ")[4].split(" ")[0])
    assert round(m["stationary/ts/gim_morl_vs_tlo/smr/p_holm"], 3) == holm_p
    assert m["stationary/ts/gim_morl_vs_tlo/smr/attainable_p"] == pytest.approx(3 * 2 / 2**10)
    assert "stationary/ts/gim_morl_vs_tlo/smr/a12" in m and "stationary/ts/gim_morl_vs_tlo/smr/hl" in m
    claims = [line for line in md.split("## Paper vs this run")[1].splitlines() if line.startswith("| ")][2:]
    verdicts = sorted(v for k, v in tags.items() if k.startswith("verdict/"))
    assert len(verdicts) == len(claims)
    first = claims[0].split(" | ")
    assert tags["verdict/" + claim_id(first[0][2:])] == f"{first[2]}: {first[0][2:]}"
    assert tags["verdict/stationary_ts/gim_morl_above_im_morl"].endswith(": stationary TS: GIM-MORL above IM-MORL")
    # the report's inputs as params, the code's provenance as tags
    assert run.data.params["compare"] == "ols,tlo,im_morl" and run.data.params["seeds"] == "as found"
    assert run.data.params["records"] == str(runs.resolve()) and run.data.params["budgets"] == "smoke"
    assert tags["gim.version"] and len(tags["mlflow.source.git.commit"]) == 40
    # the floor tests: a metric and a table row per method, scenario and group
    assert m["stationary/ts/tlo/learned"] == 1.0
    floors = json.loads(
        open(mlflow.tracking.MlflowClient().download_artifacts(run.info.run_id, "tables/floors.json")).read()
    )
    assert len(floors["data"]) == 3 * 2 * 4  # 3 scenarios x 2 groups x the paper's 4 methods
    client = mlflow.tracking.MlflowClient()
    table = json.loads(open(client.download_artifacts(run.info.run_id, "tables/comparisons.json")).read())
    assert len(table["data"]) == 3 * 2 * 2 * 3  # 3 scenarios x 2 groups x 2 metrics x 3 comparators


def test_each_report_links_the_runs_it_summarised_without_overwriting_an_earlier_link(tmp_path):
    """Two reports over the same real smoke runs: each run keeps one tag per report, each report lists the runs,
    and a phase-2 run logs phase 2's params only, with the code's commit, and its front metrics."""
    import mlflow

    from gim.metrics import front_metrics

    env = {"MLFLOW_TRACKING_URI": f"sqlite:///{tmp_path}/mlflow.db"}
    for seed in (0, 1):
        done = gim_in_process("morl", "run", "method=random_actions", f"seed={seed}", f"runs_dir={tmp_path}", env=env)
        assert done.returncode == 0, done.stderr
    for _ in range(2):
        assert _report(tmp_path, tmp_path, "--compare", "random-actions").returncode == 0
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/mlflow.db")
    found = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    reports = [r for r in found if r.data.tags.get("phase") == "report"]
    morl = [r for r in found if r.data.tags.get("phase") == "morl"]
    assert len(reports) == 2 and len(morl) == 2
    client = mlflow.tracking.MlflowClient()
    for rep in reports:
        listed = json.loads(open(client.download_artifacts(rep.info.run_id, "summarised_runs.json")).read())
        assert sorted(listed["run_ids"]) == sorted(r.info.run_id for r in morl)
        assert rep.data.tags["gim.summarised_runs"] == "2"
    for run in morl:
        links = {k for k, v in run.data.tags.items() if k.startswith("gim.report.") and v == "summarised"}
        assert links == {f"gim.report.{rep.info.run_id}" for rep in reports}
        params = run.data.params
        assert params["method.name"] == "random_actions" and "protocol.train_episodes" in params
        assert not any(k.startswith(("sampler.", "lifelong.")) for k in params)  # phase 1's sampler, the extension
        assert "skill_learning.tau" in params  # it shapes GIM-MORL's skill line
        assert len(run.data.tags["mlflow.source.git.commit"]) == 40
        # the run's front metrics, as MORL-Baselines logs them, from its own test points and the scenario's reference
        seed = run.data.params["seed"]
        summary = json.loads((tmp_path / f"morl/ts/stationary/random_actions/seed{seed}/summary.json").read_text())
        want = front_metrics(
            np.asarray(summary["mean_vector_returns"]), np.asarray(summary["test_preferences"]), np.array([-151.0, 0.0])
        )
        assert {k: run.data.metrics[f"front/{k}"] for k in want} == pytest.approx(want)
        front = pd.read_csv(tmp_path / f"morl/ts/stationary/random_actions/seed{seed}/front.csv")
        assert len(front) == 10 and np.allclose(front[["return1", "return2"]], summary["mean_vector_returns"])


def test_bad_records_are_refused_with_their_reasons_and_the_report_still_builds(tmp_path):
    runs = tmp_path / "records"
    _write_records(runs, methods=("gim_morl", "im_morl"), seeds=range(6))
    ts = runs / "morl" / "ts" / "stationary"

    def edit(method, k, **change):
        f = ts / method / f"seed{k}" / "summary.json"
        data = json.loads(f.read_text())
        data.update(change)
        f.write_text(json.dumps(data).replace('"NaN-here"', "NaN"))

    edit("gim_morl", 0, median_scalarised=["NaN-here"] + [1.0] * 9)  # a NaN median
    edit("gim_morl", 1, median_scalarised=[1.0] * 7)  # shortened: 7 medians for 10 preferences
    edit("im_morl", 2, seed="two")  # a string seed
    (ts / "im_morl" / "seed3" / "episodes.csv").write_text("phase,scalarised\ntrain,abc\n")  # not a number
    edit("im_morl", 4, mean_vector_returns=[[1.0, 2.0, 3.0]] * 10)  # three objectives where TS has two
    out = _report(tmp_path, runs, "--compare", "im-morl")
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "out" / "report.md").read_text()
    section = md.split("## Records refused")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines() if line.startswith("| ") and "/morl/" in line]
    assert len(rows) == 5
    why = {
        line.split(" | ")[0].rsplit("/", 2)[-2] + "/" + line.split(" | ")[0].rsplit("/", 1)[-1]: line for line in rows
    }
    assert "not all finite" in why["gim_morl/seed0"]
    assert "7 medians for 10 test preferences" in why["gim_morl/seed1"]
    assert "seed is not a whole number" in why["im_morl/seed2"]
    assert "episodes.csv has a return that is not a number" in why["im_morl/seed3"]
    assert "its vector returns have 3 objectives; scenario ts has 2" in why["im_morl/seed4"]
    assert out.stdout.count("  refused: ") == 5


def test_with_runs_alone_the_report_and_its_mlflow_store_go_with_those_records(tmp_path, monkeypatch, capsys):
    """``gim report --runs X``, no --out, no runs_dir: the report in X/report, its MLflow run in X/mlflow.db with its
    artifacts under X (as --help says), and nothing under the default runs_dir."""
    import mlflow

    from conftest import run_cli

    runs = tmp_path / "records"
    _write_records(runs)
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    code, out, err = run_cli(monkeypatch, capsys, "report", "--runs", str(runs), "--compare", "im-morl")
    assert code == 0, err
    assert (runs / "report" / "report.md").is_file() and f"wrote {runs / 'report' / 'report.html'}" in out
    assert not (tmp_path / "runs").exists()
    mlflow.set_tracking_uri(f"sqlite:///{runs}/mlflow.db")
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    assert run.info.artifact_uri.startswith(str(runs.resolve() / "mlartifacts"))
