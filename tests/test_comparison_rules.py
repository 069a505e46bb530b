"""The comparison's rules, round two: equal interaction, symmetric test learning, RFPB's windows, no lost
transition, and the extension's detection judged by a permutation test."""

import numpy as np
import pytest
import torch

from gim.config import compose
from gim.envs import make_env
from gim.errors import UserError
from gim.morl.drift import agent_delays, circular_shift_p, pooled_shift_p
from gim.morl.methods import method_class
from gim.morl.methods.base import estimate_split, keeps_adapted
from gim.morl.protocol import check_budget
from gim.morl.rfpb import Steppingstone

from conftest import constant_library


def _method(tmp_path, name, *extra):
    cfg = compose(["scenario=ts", f"method={name}", f"runs_dir={tmp_path}", *extra])
    library = constant_library(tmp_path) if method_class(name).uses_skills else None
    return method_class(name)(cfg, make_env(cfg), 0, library)


def test_value_estimates_are_part_of_the_training_block():
    assert [estimate_split(10, 2), estimate_split(1, 1), estimate_split(3, 5), estimate_split(4, 0)] == [2, 0, 2, 0]
    with pytest.raises(UserError, match="protocol.eval_episodes=2 leaves no learning episode in a block of 2"):
        check_budget(
            compose(["protocol.eval_episodes=2", "protocol.episodes_per_preference=2", "protocol.train_episodes=12"])
        )


@pytest.mark.parametrize("name", ["ols", "tlo"])
def test_ols_and_tlo_estimate_their_value_inside_the_block(tmp_path, name):
    m = _method(
        tmp_path, name, "protocol.episodes_per_preference=3", "protocol.eval_episodes=1", "protocol.train_episodes=18"
    )
    try:
        _, records = m.train_block(0, 3)
        # three protocol episodes in all, numbered by the protocol's clock: two learn, the last estimates
        assert [r.episode for r in records] == [0, 1, 2]
        assert [r.kind for r in records] == ["learn", "learn", "value_estimate"]
        assert m.recorder.bookkeeping_episodes == 0 and m.recorder.episode == 3
        np.testing.assert_allclose(m.members[0]["value"], records[-1].vector_return)
        # the estimate's transitions are stored and trained on as every other control step
        model = m.agent.model
        assert model.replay_buffer.size() == sum(r.length for r in records)
        assert model._n_updates == sum(r.length for r in records) - int(model.learning_starts)
    finally:
        m.close()


def test_the_write_back_rule_compares_under_the_served_weight():
    w = np.array([0.25, 0.75])
    assert keeps_adapted(w, [np.array([-10.0, 4.0]), np.array([-12.0, 4.0])], [-11.0, 4.0])  # equal: kept
    assert not keeps_adapted(w, [np.array([-20.0, 4.0])], [-11.0, 4.0])
    assert keeps_adapted(w, [np.array([-20.0, 8.0])], [-11.0, 4.0])  # worse on time, better under w
    assert not keeps_adapted(w, [], [-11.0, 4.0])


@pytest.mark.parametrize("name", ["ols", "tlo"])
def test_ols_and_tlo_keep_what_they_learned_in_a_test_block(tmp_path, name):
    m = _method(tmp_path, name)
    try:
        for b in range(2):
            m.train_block(b, 1)
        members = m.members if name == "ols" else [m.members[k] for k in sorted(m.members)]
        params = (lambda x: x["payload"]) if name == "ols" else (lambda x: x["params"])
        w = np.array([0.5, 0.5])
        # a member whose estimate any test return reaches: the adapted policy replaces it
        for x in members:
            x["value"] = [-1e9, -1e9]
        before = {k: v.clone() for k, v in params(members[0]).items()}
        records = m.test_block(w, 2, 0)
        served = m.members[0] if name == "ols" else m.members[sorted(m.members)[0]]
        np.testing.assert_allclose(served["value"], np.mean([r.vector_return for r in records], axis=0))
        assert any(not torch.equal(before[k], v) for k, v in params(served).items())  # it learned, and kept it
        # a member no test return can reach: the adaptation is thrown away
        for x in m.members if name == "ols" else m.members.values():
            x["value"] = [1e9, 1e9]
        kept = {k: v.clone() for k, v in params(served).items()}
        m.test_block(w, 2, 1)
        served = m.members[0] if name == "ols" else m.members[sorted(m.members)[0]]
        assert served["value"] == [1e9, 1e9]
        assert all(torch.equal(kept[k], v) for k, v in params(served).items())
    finally:
        m.close()


def test_a_bootstrapped_policy_starts_its_own_returns_window(tmp_path):
    m = _method(tmp_path, "im_morl")
    try:
        params = {k: v.detach().clone() for k, v in m.model.policy.state_dict().items()}
        pref = np.array([0.9, 0.1])
        m.store.policies[m.store.region_of(pref)] = Steppingstone(params, [5.0, 6.0, 7.0])
        m._switch(pref, 1)
        # the stored policy was chosen (theta' = its parameters) but its window stays its own
        assert all(torch.equal(params[k], v) for k, v in m.model.policy.state_dict().items())
        assert m.current.returns == []
        records = m._learn(1, 2)
        assert m.current.returns == [pytest.approx(float(np.dot(pref, records[0].vector_return)))]
        assert m.store.policies[m.store.region_of(pref)].returns == [5.0, 6.0, 7.0]
    finally:
        m.close()


@pytest.mark.parametrize("name", ["im_morl", "ols", "gim_morl"])
def test_every_control_step_enters_the_replay_buffer(tmp_path, name):
    """SB3 stops before storing the step that ends a block; the project's callback stores it (and trains on it)."""
    m = _method(tmp_path, name)
    try:
        played = []
        for b in range(2):
            _, records = m.train_block(b, 1)
            played += records
        model = m.model if name != "ols" else m.agent.model
        steps = [r.length for r in played]
        if name == "gim_morl":  # a decision per skill of skill_steps control steps
            k = int(m.cfg.method.skill_steps)
            assert model.replay_buffer.size() == sum(-(-n // k) for n in steps)
        else:
            assert model.replay_buffer.size() == sum(steps)
        # one gradient step per control step past learning_starts (HDDPG: skill_steps per decision)
        assert model._n_updates > 0
    finally:
        m.close()


def test_the_circular_shift_test_finds_planted_alarms_and_not_random_ones():
    episodes, moves = 400, list(range(40, 400, 40))
    planted = [m + 3 for m in moves]
    # with a window as long as the gap between moves every alarm detects some move: no evidence either way
    detected, p, null = circular_shift_p(moves, planted, 40, episodes)
    assert detected == 9 and len(null) == episodes
    assert p == pytest.approx(np.mean([x >= 9 for x in null])) and p >= 0.05
    # alarms at random times, as many: their detections are what chance gives
    rng = np.random.default_rng(0)
    random_alarms = sorted(rng.choice(episodes, size=9, replace=False).tolist())
    d2, p2, _ = circular_shift_p(moves, random_alarms, 5, episodes)
    _, p_planted, _ = circular_shift_p(moves, planted, 5, episodes)
    assert p_planted < 0.02 and p2 > 0.05
    # pooled over runs: planted alarms in three runs are far beyond chance
    nulls = [circular_shift_p(moves, planted, 5, episodes)[2]] * 3
    assert pooled_shift_p(nulls, [9, 9, 9]) < 0.01
    assert circular_shift_p([], planted, 5, episodes)[1] == 1.0


def test_the_agent_acts_on_an_alarm_at_the_next_block():
    # blocks of 10 episodes; a move at 40, its alarm at 43: the agent acts at episode 50 (10 after the move)
    assert agent_delays([40, 80], [43, 95], 40, list(range(0, 120, 10))) == [10, 20]
    assert agent_delays([40], [], 40, list(range(0, 120, 10))) == []
