"""A fair comparison: the same layouts, the same training budget and the same rules for every method, and floors."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from gim.config import compose, config_dir
from gim.errors import UserError
from gim.morl.methods import method_class, methods
from gim.morl.methods.base import Floor, play
from gim.morl.methods.ols import CornerSearch
from gim.morl.protocol import run_protocol, train_block_sizes
from gim.morl.rules import (
    PAPER_RULES,
    TEST_LEARNING,
    older_rules,
    rule_differences,
    rules_of,
    updates_per_control_step,
)

from conftest import constant_library, installed_methods


def test_every_method_meets_the_same_layouts_and_spends_the_whole_training_budget(tmp_path, monkeypatch):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    constant_library(tmp_path)
    every = 4  # the smoke budget's move interval: 4 training blocks of 1 episode
    frames, summaries = {}, {}
    for m in installed_methods():
        cfg = compose(
            ["scenario=ts", "stationary=false", f"method={m}", f"skills={tmp_path / 'lib'}", f"runs_dir={tmp_path}"]
        )
        assert int(cfg.env.nonstationary.every_episodes) == every
        summaries[m] = run_protocol(cfg, progress=False)
        frames[m] = pd.read_csv(tmp_path / "morl" / "ts" / "nonstationary" / m / "seed0" / "episodes.csv")
    n_train = int(cfg.protocol.train_episodes)
    reference = None
    for m, df in frames.items():
        played = df[df.phase != "bookkeeping"]
        learns = method_class(m).learns  # the floors and the ceiling play no training phase
        # every learner spends exactly the training budget; a floor learns nothing and plays none of it
        assert summaries[m]["train_episodes_used"] == (n_train if learns else 0)
        assert (played.phase == "train").sum() == (n_train if learns else 0)
        # protocol episodes are numbered by the protocol's clock, the layout is a function of that number alone
        first = 0 if learns else n_train
        assert played.episode.tolist() == list(range(first, n_train + 10))
        assert played.layout.tolist() == [e // every for e in played.episode]
        if learns:
            if reference is None:
                reference = played[["episode", "layout", "layout_hash"]].reset_index(drop=True)
            pd.testing.assert_frame_equal(
                played[["episode", "layout", "layout_hash"]].reset_index(drop=True), reference
            )
        else:
            test = played[played.phase == "test"][["episode", "layout", "layout_hash"]].reset_index(drop=True)
            pd.testing.assert_frame_equal(test, reference[reference.episode >= n_train].reset_index(drop=True))
    # the object positions change exactly where the schedule moves them
    changed = (reference.layout_hash != reference.layout_hash.shift()).tolist()[1:]
    assert changed == [e % every == 0 for e in reference.episode[1:]]
    # every method interacts with the world equally: the same episodes per phase, no bookkeeping rollouts besides,
    # and control steps that differ only as episode lengths do (each episode lasts 1 to 150 steps)
    n_test = 10 * int(cfg.protocol.test_episodes)
    learners = [m for m in frames if method_class(m).learns]
    for m in frames:
        used, steps = summaries[m]["env_episodes_used"], summaries[m]["control_steps_used"]
        assert used == {"train": n_train if m in learners else 0, "bookkeeping": 0, "test": n_test}
        for phase in ("train", "test"):
            assert steps[phase] == int(frames[m][frames[m].phase == phase].length.sum())
            assert used[phase] <= steps[phase] <= 150 * used[phase]
    spread = 149 * n_train
    train_steps = [summaries[m]["control_steps_used"]["train"] for m in learners]
    assert max(train_steps) - min(train_steps) <= spread


def test_the_training_blocks_are_the_same_for_every_method_and_the_last_may_be_short():
    assert train_block_sizes(compose(["budget=default"])) == [4] * 22
    assert train_block_sizes(compose(["budget=long"])) == [10] * 24
    cfg = compose(["protocol.train_episodes=23", "protocol.episodes_per_preference=4", "protocol.preference_step=1"])
    assert train_block_sizes(cfg) == [4, 4, 4, 4, 4, 3]


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            ["budget=long", "protocol.train_episodes=40", "protocol.episodes_per_preference=8"],
            "5 training blocks (40 episodes / 8 per block) are too few: the preference explorer has 11 candidate "
            "preferences and needs at least 22 blocks",
        ),
        (["scenario=ts", "protocol.preference_step=1", "protocol.train_episodes=4"], "4 training blocks are fewer"),
        (["protocol.preference_step=0"], "protocol.preference_step must be in (0, 1] (got 0)"),
    ],
)
def test_a_budget_too_small_for_a_method_is_refused_before_anything_runs(tmp_path, overrides, message):
    with pytest.raises(UserError, match=message.replace("(", r"\(").replace(")", r"\)")):
        run_protocol(compose([*overrides, "method=ols", f"runs_dir={tmp_path}"]), progress=False)
    assert not (tmp_path / "morl").exists()


def test_every_shipped_budget_lets_the_explorer_choose():
    for budget in ("smoke", "default", "long", "paper"):
        cfg = compose([f"budget={budget}"])
        arms = round(1 / float(cfg.protocol.preference_step)) + 1
        assert len(train_block_sizes(cfg)) >= 2 * arms, budget


def test_ols_with_reuse_a_remeasured_member_opens_a_new_corner_weight():
    search = CornerSearch(epsilon=1e-6)
    points = [np.array([10.0, 0.0]), np.array([0.0, 10.0])]
    while (w := search.next_weight()) is not None:
        search.add(w, max(points, key=lambda p: w @ p), payload=tuple(w))
    # converged: the two ends plus (0.5, 0.5), whose value 5 improved nothing
    assert [m["value"] for m in search.members] == [[10.0, 0.0], [0.0, 10.0]]
    assert [tuple(w) for w, _ in search.searched] == [(1.0, 0.0), (0.0, 1.0), (0.5, 0.5)]
    # member 0, retrained at its weight (1, 0), measures (10, 6): S's envelope gets a kink at w1 = 4/14,
    # where the searched bounds (v1 <= 10, v2 <= 10, v1 + v2 <= 16) allow 62/7 against S's 50/7
    search.replace(0, np.array([10.0, 6.0]), payload="retrained")
    assert search.members[0]["payload"] == "retrained" and search.members[0]["weight"] == [1.0, 0.0]
    assert [u for _, u in search.searched] == [10.0, 10.0, 8.0]
    w = search.next_weight()
    np.testing.assert_allclose(w, [2 / 7, 5 / 7])
    assert search.next_weight() is None


def test_one_rule_for_all_names_every_rule_that_differs_from_the_paper():
    default = rules_of(compose(["budget=default"]))
    assert default == {
        "rules_version": 2,
        "relabel_replay": True,
        "updates_per_control_step": 1.0,
        "test_learning": TEST_LEARNING[True],
        "blocks_between_moves": 4.0,
        "hddpg_critic": str(compose(["budget=default"]).method.critic.value),
        "hddpg_acting": "critic",
        "skill_order": str(compose(["budget=default"]).method.skill_order.value),
    }
    # the paper budget differs in online test learning for every method (the project's rule) and in GIM-MORL's
    # HDDPG: a critic over the skills that it acts by, and the behaviour-ordered skill line (the project's defaults)
    paper = rules_of(compose(["budget=paper"]))
    assert rule_differences([paper]) == [
        PAPER_RULES["test_learning"][1].format(value=TEST_LEARNING[True]),
        PAPER_RULES["hddpg_critic"][1].format(value="skills"),
        PAPER_RULES["hddpg_acting"][1].format(value="critic"),
        PAPER_RULES["skill_order"][1].format(value="behaviour"),
    ]
    assert rule_differences(
        [
            rules_of(
                compose(["budget=paper", "method.critic=continuous", "method.acting=actor", "method.skill_order=paper"])
            )
        ]
    ) == [PAPER_RULES["test_learning"][1].format(value=TEST_LEARNING[True])]
    assert "the project's rule" in TEST_LEARNING[True]
    assert "GIM-MORL's HDDPG chooses skills by its critic (Algorithm 2" in PAPER_RULES["hddpg_acting"][1].format(
        value="critic"
    )
    assert not any("chooses skills" in x for x in rule_differences([rules_of(compose(["method.acting=actor"]))]))
    lines = rule_differences([default, default])
    assert len(lines) == 5 and lines[0].startswith("every learner keeps its replay buffer")
    # every learner, HDDPG included, makes one gradient step per control step
    for m in ("gim_morl", "im_morl", "ols", "tlo", "gim_morl_drift", "capql"):
        assert updates_per_control_step(compose([f"method={m}", "budget=default"])) == 1.0
    # a run recorded under the first rules is named as such, with what it differed in
    old = {"relabel_replay": True, "atomic_train_freq": 5, "test_learning": True, "nonstationary_every": 6}
    assert older_rules([old, default]) == 1
    lines = rule_differences([old])
    assert any(line.startswith("IM-MORL, OLS and TLO make one gradient step per 5 control steps") for line in lines)
    assert any("every 6 episodes" in line for line in lines)


def test_layouts_move_every_four_training_blocks_at_every_budget():
    """The paper's regime: 25 % of the objects every 100 episodes with 25-episode blocks, 4 blocks between moves."""
    for budget in ("smoke", "default", "long", "paper"):
        cfg = compose([f"budget={budget}"])
        assert int(cfg.env.nonstationary.every_episodes) == 4 * int(cfg.protocol.episodes_per_preference)
    assert int(compose(["budget=paper"]).env.nonstationary.every_episodes) == 100
    assert int(compose(["budget=default"]).env.nonstationary.every_episodes) == 16
    assert int(compose(["budget=long"]).env.nonstationary.every_episodes) == 40
    cfg = compose(["budget=long", "protocol.blocks_between_moves=2"])
    assert int(cfg.env.nonstationary.every_episodes) == 20
    assert int(compose(["env.nonstationary.every_episodes=30"]).env.nonstationary.every_episodes) == 30


def test_every_learner_reads_the_same_replay_and_test_rules():
    """The rules are protocol keys, not per-method ones: no method can be configured apart from the others."""
    for m in methods():
        node = compose([f"method={m}"]).method
        assert "online_learning" not in node and "relabel_replay" not in node


class ConstantFloor(Floor):
    """A floor for the registry test: full throttle ahead at every step."""

    name = "constant_floor"

    def test_block(self, preference, episodes, block):
        self.recorder.pop()
        play(self.recorder, lambda obs: np.ones(4, dtype=np.float32), list(range(episodes)))
        return self.recorder.pop()


def test_a_new_method_is_one_class_and_one_config_file(tmp_path, monkeypatch):
    conf = tmp_path / "conf"
    shutil.copytree(config_dir(), conf)
    (conf / "method" / "constant_floor.yaml").write_text(
        "defaults:\n  - method_schema\n  - _self_\n\nname: constant_floor\nlabel: full ahead\nrole: floor\n"
        "target: test_fair_comparison:ConstantFloor\n"
    )
    monkeypatch.setenv("GIM_CONFIG_DIR", str(conf))
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    assert "constant_floor" in methods("floor") and "constant_floor" not in methods("paper")
    s = run_protocol(compose(["method=constant_floor", f"runs_dir={tmp_path}"]), progress=False)
    assert s["method"] == "constant_floor" and s["train_episodes_used"] == 0
    assert len(s["median_scalarised"]) == 10
    from gim.reproduce import finished_runs

    assert finished_runs(tmp_path / "morl", methods(), 1, "summary.json") == 1
    from gim.evaluation.report import LABEL

    assert LABEL["constant_floor"] == "full ahead"
    manifest = json.loads(
        (
            tmp_path / "morl" / "ts" / "stationary" / "constant_floor" / "seed0" / "coverage_set" / "manifest.json"
        ).read_text()
    )
    assert manifest["members"] == []


def test_protocol_episodes_share_their_start_and_bookkeeping_sees_the_last_played_layout():
    import gymnasium as gym

    from gim.morl.methods.base import EpisodeRecorder

    def recorder():
        env = gym.make("gim/TreasureSearch-v0", layout_seed=4, non_stationary=True, disable_env_checker=True)
        env.unwrapped.cfg.nonstationary.every_episodes = 5
        return EpisodeRecorder(env, run_seed=4)

    a, b = recorder(), recorder()
    a.skip(5)
    b.skip(5)
    obs_a, _ = a.reset(seed=1)  # the method's own seed is replaced by the protocol episode's
    obs_b, _ = b.reset(seed=999)
    np.testing.assert_array_equal(obs_a, obs_b)
    assert a.unwrapped.pose == b.unwrapped.pose and a.unwrapped.layout_moves == 1  # episode 5: one move
    with a.bookkeeping():
        a.reset(seed=7)
        assert a.unwrapped.layout_moves == 0  # episode 4, the last one played, had none yet
    a.close()
    b.close()


def test_default_and_long_share_phase_1_so_their_skill_libraries_are_the_same():
    """Phase 1 does not move layouts: the move interval (which the budgets differ in) is not in its hash."""
    from gim.skills.trainer import config_hash

    default, long = compose(["budget=default", "sampler=gime"]), compose(["budget=long", "sampler=gime"])
    assert default.env.nonstationary.every_episodes != long.env.nonstationary.every_episodes
    assert config_hash(default) == config_hash(long)
    assert config_hash(default) != config_hash(compose(["budget=default", "sampler=gime", "env.camera.size=32"]))


def test_two_budgets_of_one_name_are_told_apart_by_their_recorded_counts():
    from gim.evaluation.records import budget_label
    from gim.morl.protocol import protocol_counts

    new = {"budget": "default", "protocol": protocol_counts(compose(["budget=default"]))}
    assert budget_label(new) == "default (88 training episodes in blocks of 4, 10 test episodes per preference)"
    assert budget_label({"budget": "default"}) == "default"  # a record from before the counts: the name only
    assert budget_label(new) != budget_label({"budget": "default"})
