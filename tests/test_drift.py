"""Drift-aware GIM-MORL (the project's extension): river's detectors on seeded streams with and without a change,
and the chain layout move -> alarm -> emptied windows -> the explorer revisiting the region, in a smoke run."""

import json

import numpy as np
import pandas as pd
import pytest

from gim.config import compose
from gim.morl.drift import DriftMonitor, detection_delays, false_alarms_per_100, preference_key


@pytest.fixture
def smoke_library(tmp_path):
    """A real skill library of constant skills (``conftest.constant_library``)."""
    from conftest import constant_library

    constant_library(tmp_path)
    return tmp_path / "lib"


def _returns(monitor, values):
    return [a for i, v in enumerate(values) for a in monitor.observe_return("[medium, medium]", float(v), i)]


@pytest.mark.parametrize("detector, bound", [("adwin", 70), ("page_hinkley", 50)])
def test_a_drop_of_the_returns_is_found_within_the_stated_bound_and_a_steady_stream_raises_none(detector, bound):
    """Returns N(-50, 5), then from episode 100 N(-80, 5) (a drop of 6 standard deviations), 20 seeded streams.
    The bound is measured over 50 seeds with the default parameters: ADWIN (delta 0.05) found the drop after a
    median 34 and at most 69 episodes and missed one stream of 50 (so at most one of these 20); Page-Hinkley
    (threshold 8) after a median 16, at most 50.  ADWIN, the default, raises no alarm on the same stream without
    the change (300 episodes) nor on one that rises instead (learning); Page-Hinkley raised 0.07 false alarms per
    100 episodes there, so it is only held to the bound."""
    cfg = compose(["method=gim_morl_drift", f"method.drift.detector={detector}"]).method.drift
    missed = 0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        stream = np.r_[rng.normal(-50, 5, 100), rng.normal(-80, 5, 100)]
        alarms = [a for a in _returns(DriftMonitor(cfg, ("[medium, medium]",)), stream) if a.episode >= 100]
        missed += not alarms
        if alarms:
            assert alarms[0].episode - 100 <= bound and alarms[0].statistic < alarms[0].before, seed
        if detector == "adwin":
            assert _returns(DriftMonitor(cfg, ("[medium, medium]",)), stream[:100]) == []
            assert _returns(DriftMonitor(cfg, ("[medium, medium]",)), rng.normal(-50, 5, 300)) == []
            assert _returns(DriftMonitor(cfg, ("[medium, medium]",)), stream[::-1]) == []
    assert missed <= 1  # ADWIN missed 1 stream of 50 (here: seed 18), Page-Hinkley none


def test_an_observation_stream_alarms_on_any_change_and_affects_every_region():
    rng = np.random.default_rng(0)
    m = DriftMonitor(compose(["method=gim_morl_drift"]).method.drift, ("a", "b"))
    alarms = []
    for i in range(80):
        share = rng.normal(0.1 if i < 40 else 0.5, 0.03)  # objects come into view
        alarms += m.observe_observations({"camera_treasure": float(share)}, i)
    assert alarms and alarms[0].episode >= 40 and alarms[0].stream == "obs:camera_treasure"
    assert alarms[0].regions == ("a", "b")
    none = compose(["method=gim_morl_drift", "method.drift.detector=none"]).method.drift
    assert DriftMonitor(none, ("a",)).observe_observations({"x": 1.0}, 0) == []


def test_delays_misses_and_false_alarms_against_a_hand_computed_case():
    # changes at 10, 20, 30; alarms at 3 (before any change), 12, 13, 35 (the 30 one comes late but before 30 + 10)
    delays, missed = detection_delays([10, 20, 30], [3, 12, 13, 35], horizon=10)
    assert delays == [2, 5] and missed == 1  # the change at 20 has no alarm before 30
    assert false_alarms_per_100([4, 50, 90], 300) == 1.0


def test_an_alarm_empties_the_regions_windows_the_explorer_revisits_it_and_a_weaker_policy_is_dropped(smoke_library):
    """What an alarm does, on a real smoke TS env and method.  The alarm comes from the method's own ADWIN, fed
    (after three real training blocks) a seeded return stream that drops in region [low, high]: the smoke run is too
    short for a real layout move to be found (the seeded streams above check detection)."""
    from gim.envs import make_env
    from gim.morl.methods.gim_morl_drift import DriftAwareGIMMORL
    from gim.skills.library import SkillLibrary

    cfg = compose(["method=gim_morl_drift", "stationary=false", "env.nonstationary.every_episodes=3"])
    m = DriftAwareGIMMORL(cfg, make_env(cfg), 0, SkillLibrary.load(smoke_library))
    for b in range(3):  # smoke: 3 candidate preferences (w1 = 0, 0.5, 1), one per region; each tried once
        m.train_block(b, 1)
    region = "[low, high]"
    g = m.region_of_name[region]
    arms = [i for i, p in enumerate(m.explorer.preferences) if m.store.region_of(p) == g]
    assert m.store.policies.get(g) is not None and all(m.explorer.visits[arms] > 0)
    m.store.policies[g].returns = [-10.0, -12.0, -11.0]
    rng = np.random.default_rng(0)
    alarms = []
    for i, v in enumerate(np.r_[rng.normal(-50, 5, 100), rng.normal(-80, 5, 100)]):
        for a in m.monitor.observe_return(region, float(v), 3 + i):
            m._act(a)
            alarms.append(a)
    assert alarms and alarms[0].regions == (region,)
    assert m.store.policies[g].returns == [] and m.pre_drift_beta[region] == pytest.approx(
        -11.0 - np.std([-10, -12, -11])
    )
    assert all(m.explorer.visits[arms] == 0) and all(np.isnan(m.explorer.latest[arms]))
    pref, _ = m.train_block(3, 1)  # the explorer revisits the region at once (its arms are untried again)
    assert m.store.region_of(pref) == g
    m.current.returns = [-100.0, -100.0, -100.0]  # after the alarm, this region's policy does worse than before
    m.train_block(4, 1)  # switching away: it lost its robustness, so it is not stored back
    assert g not in m.store.policies and region not in m.pre_drift_beta
    assert [e["event"] for e in m.events][-1] == "dropped" and m.events[0]["stream"] == f"return:{region}"
    m.close()


def test_a_smoke_non_stationary_run_records_its_streams_and_alarms(tmp_path, monkeypatch, smoke_library):
    from gim.morl.protocol import run_protocol

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    cfg = compose(
        [
            "method=gim_morl_drift",
            "stationary=false",
            f"runs_dir={tmp_path}",
            f"skills={smoke_library}",
            "env.nonstationary.every_episodes=8",
            "method.drift.return_scale=preference",
        ]
    )
    run_protocol(cfg, progress=False)
    run = tmp_path / "morl" / "ts" / "nonstationary" / "gim_morl_drift" / "seed0"
    drift = json.loads((run / "drift.json").read_text())
    episodes = pd.read_csv(run / "episodes.csv")
    assert drift["detector"] == "adwin" and [r["episode"] for r in drift["returns"]] == episodes.episode.tolist()
    assert all(set(a) >= {"episode", "stream", "statistic", "before", "regions"} for a in drift["alarms"])
    served = episodes[["w1", "w2"]].to_numpy()
    assert [r["preference"] for r in drift["returns"]] == served.tolist()  # each return's preference, in order
    # a resumed run rebuilds its detectors from the checkpoint: the same returns remembered at each preference
    from gim.envs import make_env
    from gim.morl.methods.gim_morl_drift import DriftAwareGIMMORL
    from gim.skills.library import SkillLibrary

    state = json.loads((run / "checkpoint" / "state.json").read_text())
    m = DriftAwareGIMMORL(cfg, make_env(cfg), 0, SkillLibrary.load(smoke_library))
    m.load(run / "checkpoint" / state["method_dir"])
    # no alarm in a run this short (each stream is watched 10 episodes first), so every return is remembered
    assert drift["alarms"] == []
    expected: dict = {}
    for r in drift["returns"]:
        expected.setdefault(preference_key(r["preference"]), []).append(r["return"])
    assert m.monitor.at_preference == expected
    m.close()


def test_detector_none_is_the_papers_gim_morl(tmp_path, monkeypatch, smoke_library):
    from gim.morl.protocol import run_protocol

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    common = ["stationary=false", f"skills={smoke_library}", "env.nonstationary.every_episodes=3"]
    a = run_protocol(compose(["method=gim_morl", f"runs_dir={tmp_path}/a", *common]), progress=False)
    b = run_protocol(
        compose(["method=gim_morl_drift", "method.drift.detector=none", f"runs_dir={tmp_path}/b", *common]),
        progress=False,
    )
    assert a["median_scalarised"] == b["median_scalarised"] and a["sum_of_median_rewards"] == b["sum_of_median_rewards"]


def test_the_reports_extension_tables_on_hand_made_records(tmp_path):
    from gim.evaluation.extension import detection_table, reward_comparison

    rows = [
        {"method": m, "scenario": "ts", "group": "nonstationary", "seed": s, "sum_median": base + s, "hv": 0.5}
        for s in range(10)
        for m, base in (("gim_morl", -100.0), ("gim_morl_drift", -90.0))
    ]
    comp = reward_comparison(pd.DataFrame(rows), "gim_morl_drift", [("nonstationary", "ts"), ("stationary", "ts")])
    (r,) = comp["sum_median"]  # the stationary cell has no runs
    assert r["wins"] == 10 and r["hl"] == 10.0 and r["p_holm"] == pytest.approx(0.001953125)
    assert r["verdict"] == "reproduced"  # better than GIM-MORL on every seed
    assert comp["hv"][0]["verdict"] == "untestable"  # every difference 0
    run = tmp_path / "morl" / "ts" / "nonstationary" / "gim_morl_drift" / "seed0"
    run.mkdir(parents=True)
    layouts = [0] * 10 + [1] * 10 + [2] * 10  # moves at episodes 10 and 20
    pd.DataFrame({"episode": range(30), "layout": layouts}).to_csv(run / "episodes.csv", index=False)
    alarms = [{"episode": e, "stream": "return:x", "statistic": 0.1, "before": 0.5, "regions": ["x"]} for e in (4, 13)]
    returns = [{"episode": e, "region": "x", "return": -1.0} for e in range(30)]
    (run / "drift.json").write_text(json.dumps({"detector": "adwin", "alarms": alarms, "returns": returns}))
    still = tmp_path / "morl" / "ts" / "stationary" / "gim_morl_drift" / "seed0"
    still.mkdir(parents=True)
    pd.DataFrame({"episode": range(50), "layout": [0] * 50}).to_csv(still / "episodes.csv", index=False)
    (still / "drift.json").write_text(json.dumps({"detector": "adwin", "alarms": alarms, "returns": returns}))
    stationary, moving = detection_table(tmp_path, "gim_morl_drift", ["ts"])
    assert moving["moves"] == 2 and moving["missed"] == 1 and moving["delay_mean"] == 3.0  # 13 - 10; 20 missed
    assert moving["alarms_per_100"] == pytest.approx(100 * 2 / 30) and moving["gap"] == 10
    assert moving["chance_missed"] == pytest.approx((1 - 2 / 30) ** 10)  # both windows are 10 episodes long
    assert stationary["moves"] == 0 and stationary["false_per_100_mean"] == 4.0  # 2 alarms in 50 episodes


def test_only_the_watched_features_raise_alarms():
    cfg = compose(["method=gim_morl_drift", "method.drift.features=[objects_in_view]"]).method.drift
    m = DriftMonitor(cfg, ("a",))
    alarms = []
    for i in range(80):  # both features step up at episode 40; only the watched one may alarm
        alarms += m.observe_observations({"objects_in_view": 0.0 if i < 40 else 1.0, "sonar_mean": i >= 40}, i)
    assert alarms and {a.stream for a in alarms} == {"obs:objects_in_view"}


def test_after_an_alarm_the_block_just_played_keeps_its_post_alarm_returns_and_wins_its_region(smoke_library):
    """An observation alarm in the middle of a block: the current policy keeps the returns from the alarm's episode
    on (the new regime's), so at the next switch it replaces the stored policy whose window was emptied."""
    from gim.envs import make_env
    from gim.morl.drift import Alarm
    from gim.morl.methods.gim_morl_drift import DriftAwareGIMMORL
    from gim.skills.library import SkillLibrary

    cfg = compose(["method=gim_morl_drift"])
    m = DriftAwareGIMMORL(cfg, make_env(cfg), 0, SkillLibrary.load(smoke_library))
    from gim.morl.rfpb import Steppingstone

    m.train_block(0, 1)
    outgoing, g = m.current, m.store.region_of(m.last_preference)
    stored = Steppingstone(params=dict(m.model.policy.state_dict()), returns=[-1.0, -1.0], window=m.window)
    m.store.policies[g] = stored  # a policy stored in the region being served, robust before the change
    m._act(Alarm(0, "obs:objects_in_view", 0.9, 0.1, tuple(m.region_of_name)), post_alarm=[-5.0, -6.0])
    assert m.current.returns == [-5.0, -6.0] and stored.returns == [] and m.pre_drift_beta
    m.train_block(1, 1)  # the switch: the outgoing policy (post-alarm returns) against the emptied stored one
    assert m.store.policies[g] is outgoing  # the block's learning is kept, not lost to a tie at -inf
    m.close()


def test_the_page_hinkley_level_kept_beside_it_is_rivers_own_running_mean():
    """``StreamLevel`` reads ADWIN's public ``estimation``; for Page-Hinkley it keeps a ``river.stats.Mean``
    beside the detector, started afresh where the detector starts afresh: equal to river's private running
    mean at every step of a stream with two drops (so across its resets)."""
    from river import drift

    from gim.morl.drift import StreamLevel

    rng = np.random.default_rng(0)
    stream = np.concatenate([rng.normal(0.8, 0.05, 80), rng.normal(0.2, 0.05, 80), rng.normal(0.6, 0.05, 80)])
    level = StreamLevel(drift.PageHinkley(min_instances=10, delta=0.005, threshold=3.0, mode="down"))
    detections = 0
    for x in stream:
        level.update(float(x))
        detections += level.detector.drift_detected
        assert level.get() == level.detector._x_mean.get()
    assert detections >= 1
    adwin = StreamLevel(drift.ADWIN())
    for x in stream[:50]:
        adwin.update(float(x))
    assert adwin.get() == adwin.detector.estimation


def test_a_standardised_return_against_a_hand_computed_case():
    from gim.morl.drift import standardised_return

    # earlier -10, -12: mean -11, sd sqrt(2); -14 is z = -3 / sqrt(2) = -2.1213, Phi(z) = 0.016947
    assert standardised_return(-14.0, [-10.0, -12.0], 0.0) == pytest.approx(0.016947426762)
    assert standardised_return(-14.0, [-10.0, -12.0], 2.0) == pytest.approx(0.066807201269)  # z = -3 / 2 = -1.5
    assert standardised_return(-11.0, [-10.0, -12.0], 0.0) == 0.5
    assert standardised_return(-14.0, [-10.0], 0.0) is None  # one earlier return has no spread


def _mixed_region(seed, n, drop_at=None):
    """One region served at two preferences in turn, 4 episodes each, whose returns differ by 100 (N(-20, 5) and
    N(-120, 5)); from ``drop_at`` both drop by 30 (6 of their standard deviations, 0.3 of the stream's range)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        low = (i // 4) % 2 == 0
        mu = (-20.0 if low else -120.0) - (30.0 if drop_at is not None and i >= drop_at else 0.0)
        out.append(((0.2, 0.8) if low else (0.9, 0.1), float(rng.normal(mu, 5))))
    return out


@pytest.mark.parametrize("scale, found", [("range", 0), ("preference", 20)])
def test_a_drop_hidden_by_a_regions_mix_of_preferences_is_found_once_returns_are_standardised_per_preference(
    scale, found
):
    """Measured on 20 seeded streams (ADWIN, delta 0.05): scaled by the running range, the mixture hides the drop
    (found in none); standardised per preference, ADWIN found it in all 20, 17-23 episodes after it.  Neither raised
    an alarm on the same streams without the drop (300 episodes) or before it."""
    cfg = compose(["method=gim_morl_drift", f"method.drift.return_scale={scale}"]).method.drift
    hits = 0
    for seed in range(20):
        steady = DriftMonitor(cfg, ("r",))
        assert [
            a for i, (p, v) in enumerate(_mixed_region(seed, 300)) for a in steady.observe_return("r", v, i, p)
        ] == []
        m = DriftMonitor(cfg, ("r",))
        alarms = [
            a.episode for i, (p, v) in enumerate(_mixed_region(seed, 300, 150)) for a in m.observe_return("r", v, i, p)
        ]
        assert all(a >= 150 for a in alarms)
        hits += bool(alarms) and alarms[0] - 150 <= 25
    assert hits == found
    if scale == "preference":
        with pytest.raises(ValueError, match="needs the preference"):
            DriftMonitor(cfg, ("r",)).observe_return("r", -1.0, 0)


def test_an_alarm_on_a_region_starts_its_preferences_standardisation_afresh():
    """After an alarm, a region's preferences are standardised against the new regime's returns only (the other
    regions keep theirs); an observation alarm (every region) starts every preference afresh."""
    cfg = compose(["method=gim_morl_drift", "method.drift.return_scale=preference"]).method.drift
    m = DriftMonitor(cfg, ("a", "b"))
    m.observe_return("b", -5.0, 0, (0.9, 0.1))
    rng = np.random.default_rng(0)
    alarms = []
    for i, v in enumerate(np.r_[rng.normal(-50, 5, 100), rng.normal(-80, 5, 100)]):
        alarms += m.observe_return("a", float(v), 1 + i, (0.2, 0.8))
        if alarms:
            break
    assert alarms and alarms[0].regions == ("a",)
    assert m.at_preference[preference_key((0.2, 0.8))] == [] and m.at_preference[preference_key((0.9, 0.1))] == [-5.0]
    m.forget_preferences(("a", "b"))
    assert all(v == [] for v in m.at_preference.values())


def test_the_report_names_the_extensions_detector_settings_from_its_runs_configs(tmp_path):
    from omegaconf import OmegaConf

    from gim.evaluation.extension import detector_settings

    variants = {
        0: ["method.drift.streams=returns", "method.drift.return_scale=preference"],
        1: ["method.drift.streams=observations", "method.drift.features=[start_depth]"],
    }
    for seed, overrides in variants.items():
        run = tmp_path / "morl" / "ts" / "nonstationary" / "gim_morl_drift" / f"seed{seed}"
        run.mkdir(parents=True)
        OmegaConf.save(compose(["method=gim_morl_drift", *overrides]), run / "config.yaml")
    assert detector_settings(tmp_path, "gim_morl_drift") == [
        "detector=adwin, streams=observations, return_scale=range, features=[start_depth]",
        "detector=adwin, streams=returns, return_scale=preference, features=all",
    ]
    assert detector_settings(None, "gim_morl_drift") == []
