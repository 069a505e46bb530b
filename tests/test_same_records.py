"""docs/data/same_records.py: two runs folders' phase-2 records compared run by run, on hand-made folders."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "data"))

from same_records import compare, main  # noqa: E402


def _run(root, rel, medians, episodes="phase,scalarised\ntest,1.0\n", run_id="a"):
    d = root / "morl" / rel
    d.mkdir(parents=True)
    summary = {"median_scalarised": medians, "sum_of_median_rewards": sum(medians), "mlflow_run_id": run_id}
    (d / "summary.json").write_text(json.dumps(summary))
    (d / "episodes.csv").write_text(episodes)


def test_runs_are_the_same_only_with_the_same_episodes_and_results_and_the_mlflow_id_does_not_count(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    _run(a, "ts/stationary/ols/seed0", [1.0, 2.0])
    _run(b, "ts/stationary/ols/seed0", [1.0, 2.0], run_id="b")  # another MLflow store: the same run
    _run(a, "ts/stationary/ols/seed1", [1.0, 2.0])
    _run(b, "ts/stationary/ols/seed1", [1.0, 2.0], episodes="phase,scalarised\ntest,1.5\n")  # one episode differs
    _run(a, "sar/stationary/tlo/seed0", [0.0])
    _run(b, "sar/stationary/tlo/seed0", [0.5])  # a median differs
    _run(b, "sar/stationary/tlo/seed1", [0.0])  # not in A
    (b / "morl/rg/stationary/oracle/seed0").mkdir(parents=True)  # unfinished in B: not compared
    found = compare(a, b)
    assert found[("ols", "ts", "stationary")] == {"same": ["seed0"], "different": ["seed1"], "missing": []}
    assert found[("tlo", "sar", "stationary")] == {"same": [], "different": ["seed0"], "missing": ["seed1"]}
    assert set(found) == {("ols", "ts", "stationary"), ("tlo", "sar", "stationary")}
    assert compare(a, b, {"ols"}).keys() == {("ols", "ts", "stationary")}
    assert main([str(a), str(b)]) == 1
    assert capsys.readouterr().out.splitlines()[-1] == "total: 1 same, 2 different, 1 missing"
    assert main([str(a), str(b), "ols"]) == 1 and main([str(a), str(a)]) == 0
    # nothing to compare is no verdict: a folder without records, a method with no finished run (the report's
    # spelling im-morl, not the config's im_morl)
    assert main([str(a), str(tmp_path / "nowhere")]) == 2 and main([str(a), str(b), "im-morl"]) == 2
    (b / "morl/ts/stationary/ols/seed0/episodes.csv").unlink()
    assert compare(a, b, {"ols"})[("ols", "ts", "stationary")]["different"] == ["seed0", "seed1"]
