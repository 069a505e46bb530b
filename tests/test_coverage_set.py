"""A finished run's coverage set as an agent (``eval(obs, w)``, ``gamma``) that MORL-Baselines' evaluation calls."""

import json

import numpy as np
import pytest
import torch

from gim.config import compose
from gim.morl.coverage_set import CoverageSetAgent
from gim.morl.protocol import run_protocol

from conftest import constant_library


def _run(tmp_path, method):
    constant_library(tmp_path)
    cfg = compose([f"method={method}", "scenario=ts", f"skills={tmp_path / 'lib'}", f"runs_dir={tmp_path}"])
    run_protocol(cfg, progress=False)
    return tmp_path / "morl" / "ts" / "stationary" / method / "seed0"


def test_an_atomic_runs_agent_acts_as_the_member_its_method_serves(tmp_path):
    from gim.morl.methods import method_class
    from gim.morl.playback import actor_from_params, load_run

    folder = _run(tmp_path, "ols")
    agent = CoverageSetAgent(folder)
    run = load_run(folder)
    assert agent.gamma == 0.99
    obs, _ = agent.env().reset(seed=0)
    for w in ([0.9, 0.1], [0.2, 0.8]):
        member = method_class("ols").member_for(run.members, np.array(w))
        with torch.no_grad():
            want = actor_from_params(member.params)(torch.as_tensor(obs).reshape(1, -1)).numpy()[0]
        np.testing.assert_array_equal(agent.eval(obs, np.array(w)), want)


def test_a_skill_runs_agent_picks_along_its_runs_skill_line_every_skill_steps_and_at_each_reset(tmp_path):
    from gim.morl.hddpg import decode_skill

    folder = _run(tmp_path, "gim_morl")
    agent = CoverageSetAgent(folder)
    line = json.loads((folder / "skill_choices.json").read_text())["line"]
    assert [agent.library.names[i] for i in agent.line] == line  # the run's own line, not the table's order
    env = agent.env()
    w = np.array(agent.run.test_preferences[0])
    obs, _ = env.reset(seed=0)
    actions, decisions = [], []
    for t in range(12):
        if agent._left == 0:
            decisions.append(t)
            choice = agent._act(agent.member(w), obs)
            want = agent.line[decode_skill(float(choice[0]), len(agent.line))]
        a = agent.eval(obs, w)
        np.testing.assert_allclose(a, agent.library.act(want, obs))  # the decided skill drives the wheels
        actions.append(a)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    assert decisions[:3] == [0, 5, 10][: len(decisions[:3])]  # method.skill_steps = 5
    agent.eval(obs, w)
    env.reset(seed=1)
    assert agent._left == 0  # a reset restarts the skill clock


def test_a_floor_has_no_agent(tmp_path):
    from gim.errors import UserError

    folder = _run(tmp_path, "random_actions")
    with pytest.raises(UserError, match="random_actions kept no policies to evaluate"):
        CoverageSetAgent(folder)


def test_morl_baselines_evaluates_a_project_run_as_the_projects_own_loop_does(tmp_path):
    """The optional extra (``pip install -e .[peers]``): MORL-Baselines' ``policy_evaluation_mo`` on a run's
    coverage set gives the vector return of the same episodes played by a plain loop over ``agent.eval``."""
    evaluation = pytest.importorskip("morl_baselines.common.evaluation")
    folder = _run(tmp_path, "ols")
    agent = CoverageSetAgent(folder)
    w = np.array([0.7, 0.3])
    theirs_env, ours_env = agent.env(), agent.env()
    theirs_env.reset(seed=3)
    ours_env.reset(seed=3)
    theirs = evaluation.policy_evaluation_mo(agent, theirs_env, w, rep=2)
    returns = []
    for _ in range(2):
        obs, _ = ours_env.reset()
        total, done = np.zeros(2), False
        while not done:
            obs, r, term, trunc, _ = ours_env.step(agent.eval(obs, w))
            total += r
            done = term or trunc
        returns.append(total)
    np.testing.assert_allclose(theirs[2], np.mean(returns, axis=0))
    assert theirs[0] == pytest.approx(float(np.dot(w, np.mean(returns, axis=0))))
