"""CAPQL (Lu, Herman and Yu, ICLR 2023), MORL-Baselines' implementation, playing the project's protocol: a
modern continuous MORL method beside the paper's comparison (``role: reference``), never in its claims.

MORL-Baselines' ``CAPQL.train`` runs a loop of its own: its own resets, a checkpoint file written at every
step, wandb.  To play the same protocol as every method here, this method uses only what MORL-Baselines makes
public, and drives the loop itself:

- the agent (``CAPQL(env, ..., log=False)``): its networks, optimisers and ``update()`` (SAC over
  preference-conditioned critics; ``gradient_updates`` gradient steps per call), called after every control
  step past the first ``learning_starts`` and kept or emptied across blocks by ``protocol.relabel_replay``,
  counted as SB3 counts them for every other learner here (:func:`gim.ddpg.prepare_replay`);
- ``WeightSamplerAngle`` with ``CAPQL.train``'s angle (22.5 degrees around the equal weight): a new weight at
  every control step, as ``CAPQL.train`` draws it;
- ``ReplayMemory.push`` with each transition's weight and vector reward (``terminated`` as its done, as
  ``CAPQL.train`` stores it);
- the action: uniform random during the warm-up steps, then ``policy.get_action(obs, w)`` (the policy's mean,
  as ``CAPQL.train`` acts: CAPQL explores through the weights it draws, not with action noise, so its test
  episodes, learning or not, carry no exploration noise while the DDPG learners' learning test episodes do);
- ``eval(obs, w)``: the deterministic action for a test preference.

The protocol's :class:`~gim.morl.methods.base.EpisodeRecorder` seeds every episode and drives the layout
clock, so CAPQL plays the same episodes, layouts and control steps as every method.  A training block's
preference (``episodes.csv``'s ``w1``) is the mean of the weights drawn in it.  With ``protocol.test_learning``
the test phase goes on learning at the test preference (the weight fixed), as every method's does.

Randomness: CAPQL draws from Python's ``random`` (the replay memory), torch's global generator (the weight
sampler, the policy's samples in ``update``) and, here, one numpy generator for the warm-up actions; all three
are seeded at the start of each block from the run's seed, so a resumed run continues exactly.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np

from gim.checkpoint import load_state, save_state
from gim.envs.wrappers import scalarise
from gim.errors import UserError
from gim.morl.coverage_set import CoverageMember
from gim.morl.methods.base import TEST_STREAM, TRAIN_STREAM, EpisodeRecord, Method
from gim.runs import stream_seed

#: the MORL-Baselines version the wrapper is written against (its CAPQL module's public names)
MORL_BASELINES = "1.3"
INSTALL = "method=capql needs MORL-Baselines (the optional extra): pip install -e '.[peers]'"


def _capql_module():
    """MORL-Baselines' CAPQL module, or UserError (one line) without the optional extra."""
    try:
        from morl_baselines.multi_policy.capql import capql
    except ImportError as exc:
        raise UserError(f"{INSTALL} ({exc.__class__.__name__}: {exc})") from exc
    return capql


class CAPQL(Method):
    """One preference-conditioned SAC (CAPQL) trained over weights near the equal one, served at every test
    preference by its own policy."""

    name = "capql"
    plays_back = False  # its member is a preference-conditioned policy, not an SB3 actor
    requires = ("morl_baselines",)
    install = "pip install -e '.[peers]' (MORL-Baselines, the optional extra)"

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        super().__init__(cfg, env, seed, library, device)
        import torch

        capql = _capql_module()
        m = cfg.method
        torch.manual_seed(stream_seed(self.seed, 41))  # the networks' initial weights
        self.agent = capql.CAPQL(
            self.recorder,
            learning_rate=float(m.learning_rate),
            gamma=float(m.gamma),
            tau=float(m.tau),
            buffer_size=int(m.buffer_size),
            net_arch=list(m.net_arch),
            batch_size=int(m.batch_size),
            num_q_nets=int(m.num_q_nets),
            alpha=float(m.alpha),
            learning_starts=int(m.learning_starts),
            gradient_updates=int(m.gradient_updates),
            log=False,
            seed=int(self.seed),
            device=self.device,
        )
        self.sampler = capql.WeightSamplerAngle(self.n_objectives, float(np.deg2rad(float(m.weight_angle_deg))))
        space = self.recorder.action_space
        self.low, self.high = np.asarray(space.low, dtype=np.float64), np.asarray(space.high, dtype=np.float64)
        self.log: list[dict] = []

    # -- the loop CAPQL.train runs, on the protocol's episodes ----------------------------------------------
    def _seed_block(self, stream: int, block: int) -> np.random.Generator:
        import torch

        s = stream_seed(self.seed, stream, block)
        random.seed(s)
        torch.manual_seed(s)
        return np.random.default_rng(s)

    def _begin_block(self, learning: bool) -> None:
        """The protocol's replay rule, as :func:`gim.ddpg.prepare_replay` sets it for every learner: the memory
        kept across blocks (``protocol.relabel_replay``: CAPQL's transitions carry their own weight, so nothing
        is relabelled) with updates from the block's first step once it holds ``learning_starts``
        transitions, or emptied at every block (Algorithm 2's initialisation) with ``learning_starts`` warm-up
        steps again."""
        memory, starts = self.agent.replay_buffer, int(self.agent.learning_starts)
        if not learning:
            self.starts = 0
        elif bool(self.cfg.protocol.relabel_replay):
            self.starts = 0 if len(memory) >= starts else starts
        else:
            memory.buffer, memory.position = [], 0
            self.starts = starts
        self.steps = 0  # control steps of this block (SB3's num_timesteps within one learn())

    def _episodes(self, episodes: int, rng: np.random.Generator, fixed: np.ndarray | None, learning: bool):
        """``episodes`` protocol episodes; the weight drawn per step (or ``fixed``); learning when asked, by SB3's
        counting for every learner here: a uniform random action while fewer than ``starts`` steps of the block
        are played, an update after each step once more than ``starts`` are.  Returns the records and the
        weights used."""
        import torch

        agent = self.agent
        self._begin_block(learning)
        drawn = []
        self.recorder.pop()
        for _ in range(int(episodes)):
            obs, _ = self.recorder.reset()
            done = False
            while not done:
                if fixed is None:
                    agent_w = self.sampler.sample(1).view(-1).to(agent.device)
                    w = agent_w.cpu().numpy()
                else:
                    w = fixed.astype(np.float32)
                    agent_w = torch.as_tensor(w, device=agent.device)
                drawn.append(w)
                if learning and self.steps < self.starts:
                    action = rng.uniform(self.low, self.high).astype(np.float32)
                else:
                    with torch.no_grad():
                        t_obs = torch.as_tensor(obs, dtype=torch.float32, device=agent.device)
                        action = agent.policy.get_action(t_obs, agent_w).cpu().numpy()
                next_obs, vector_reward, terminated, truncated, _ = self.recorder.step(action)
                if learning:
                    agent.global_step += 1
                    self.steps += 1
                    agent.replay_buffer.push(obs, action, w, vector_reward, next_obs, terminated)
                    # CAPQL's memory samples without replacement: an update needs a full mini-batch in it
                    if self.steps > self.starts and len(agent.replay_buffer) >= agent.batch_size:
                        agent.update()
                obs, done = next_obs, terminated or truncated
        return self.recorder.pop(), np.asarray(drawn, dtype=np.float64)

    def train_block(self, block: int, episodes: int):
        self.recorder.unwrapped.rebuild()  # same physics history from every checkpoint on
        rng = self._seed_block(TRAIN_STREAM, block)
        records, weights = self._episodes(episodes, rng, None, learning=True)
        pref = weights.mean(axis=0) if len(weights) else np.full(self.n_objectives, 1.0 / self.n_objectives)
        self.log.append({"phase": "train", "block": block, "w1": float(pref[0]), "steps": len(weights)})
        return pref, records

    def test_block(self, preference, episodes, block) -> list[EpisodeRecord]:
        self.recorder.unwrapped.rebuild()
        rng = self._seed_block(TEST_STREAM, block)
        learning = bool(self.cfg.protocol.test_learning)
        records, _ = self._episodes(episodes, rng, np.asarray(preference, dtype=np.float64), learning)
        returns = [scalarise(r.vector_return, preference) for r in records]
        self.log.append({"phase": "test", "block": block, "w1": float(preference[0]), "mean": float(np.mean(returns))})
        return records

    # -- checkpoints: tensors in safetensors, the replay memory in npz (no pickle) ---------------------------
    def _networks(self) -> dict:
        a = self.agent
        nets = {"policy": a.policy.state_dict()}
        for i, (q, t) in enumerate(zip(a.q_nets, a.target_q_nets, strict=True)):
            nets[f"q{i}"], nets[f"target_q{i}"] = q.state_dict(), t.state_dict()
        return nets

    def save(self, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        a = self.agent
        save_state(
            folder / "capql",
            {
                "networks": self._networks(),
                "q_optim": a.q_optim.state_dict(),
                "policy_optim": a.policy_optim.state_dict(),
            },
        )
        memory = a.replay_buffer
        arrays = {}
        if memory.buffer:
            for k, name in enumerate(("obs", "action", "w", "reward", "next_obs", "done")):
                arrays[name] = np.stack([np.asarray(t[k]) for t in memory.buffer])
        np.savez(folder / "replay.npz", **arrays)
        meta = {"global_step": int(a.global_step), "position": int(memory.position), "log": self.log}
        (folder / "method.json").write_text(json.dumps(meta))

    def load(self, folder: Path) -> None:
        a = self.agent
        state = load_state(folder / "capql")
        nets = state["networks"]
        a.policy.load_state_dict(nets["policy"])
        for i, (q, t) in enumerate(zip(a.q_nets, a.target_q_nets, strict=True)):
            q.load_state_dict(nets[f"q{i}"])
            t.load_state_dict(nets[f"target_q{i}"])
        a.q_optim.load_state_dict(state["q_optim"])
        a.policy_optim.load_state_dict(state["policy_optim"])
        meta = json.loads((folder / "method.json").read_text())
        with np.load(folder / "replay.npz", allow_pickle=False) as z:
            cols = [z[n] for n in ("obs", "action", "w", "reward", "next_obs", "done")] if "obs" in z else []
        a.replay_buffer.buffer = [tuple(c[i] for c in cols) for i in range(len(cols[0]))] if cols else []
        a.replay_buffer.position = int(meta["position"])
        a.global_step = int(meta["global_step"])
        self.log = meta["log"]

    def write_records(self, folder) -> None:
        (Path(folder) / "capql.json").write_text(json.dumps({"morl_baselines": MORL_BASELINES, "log": self.log}))

    def coverage_set(self) -> list[CoverageMember]:
        """One member: the preference-conditioned policy (its parameters under ``policy.``), serving every
        preference."""
        params = {f"policy.{k}": v.detach().cpu().clone() for k, v in self.agent.policy.state_dict().items()}
        return [CoverageMember(name="conditioned policy", params=params, region=[])]

    @classmethod
    def member_for(cls, members, preference):
        return members[0] if members else None
