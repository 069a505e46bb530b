"""IM-MORL (Abdelfattah et al. 2018): preference explorer + RFPB + DDPG over atomic actions.

Training phase: blocks of ``episodes_per_preference`` episodes; before each,
the explorer picks a preference and RFPB (Algorithm 1) bootstraps the policy
for it from the steppingstone store; the optimiser then learns on the
scalarised reward ``P . r``, its replay buffer either emptied (Algorithm 2's
initialisation, ``protocol.relabel_replay=false``) or kept with every reward
relabelled for ``P`` (the project's default, ``gim/morl/replay.py``).
Testing phase: RFPB bootstraps the policy for each test preference, which
then learns online with exploration noise (``protocol.test_learning``, the
same rule as every method's) or is served deterministically.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from gim.checkpoint import load_policies, load_state, save_policies, save_state
from gim.ddpg import (
    PolicyDDPG,
    deterministic_actor,
    learn_episodes,
    make_ddpg,
    prepare_replay,
)
from gim.envs.wrappers import LinearScalarisation, scalarise
from gim.morl.coverage_set import CoverageMember
from gim.morl.critic_acting import CriticActing, CriticActingDDPG, acting_metrics, acting_of
from gim.morl.explorer import PreferenceExplorer
from gim.morl.methods.base import EpisodeRecord, Method, fresh_policy, play
from gim.morl.replay import RelabellingReplayBuffer
from gim.morl.rfpb import PolicyStore, Steppingstone, bootstrap, region_name
from gim.runs import stream_seed
from gim.skills.samplers import GimeParams

TRAIN, TEST = 1, 2


class IMMORL(Method):
    """Explorer + RFPB + SB3 DDPG over the four wheel controls."""

    member_legend = " (RFPB region)"

    name = "im_morl"

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        super().__init__(cfg, env, seed, library, device)
        m = cfg.method
        step = float(cfg.protocol.preference_step)
        self.explorer = PreferenceExplorer(stream_seed(self.seed, 21), GimeParams(**dict(m.explorer)), step=step)
        self.store = PolicyStore(self.n_objectives)
        self.kappa, self.window = float(m.kappa), int(m.window)
        self.relabel = bool(cfg.protocol.relabel_replay)
        self.env = self.make_env()
        self.model = self.make_model()
        self.learning_starts = int(self.model.learning_starts)
        self.current: Steppingstone | None = None  # the policy serving the last preference
        self.last_preference: np.ndarray | None = None
        self.log: list[dict[str, Any]] = []

    # -- the optimiser (GIM-MORL overrides these two) ---------------------
    def make_env(self):
        pref = np.full(self.n_objectives, 1.0 / self.n_objectives)
        return LinearScalarisation(self.recorder, pref)

    def optimiser_class(self):
        """The DDPG over the wheel controls: acting by its actor (the paper's), or by its critic's best candidate
        (``method.acting=critic``, :mod:`gim.morl.critic_acting`)."""
        if acting_of(self.cfg) == "critic":
            return CriticActingDDPG, {"acting": "critic"}
        return PolicyDDPG, {}

    reward_key = "vector_reward"  # the info entry whose preference product is a transition's reward

    def make_model(self):
        cls, extra = self.optimiser_class()
        if self.relabel:
            extra = dict(
                extra,
                replay_buffer_class=RelabellingReplayBuffer,
                replay_buffer_kwargs={
                    "n_objectives": self.n_objectives,
                    "info_key": self.reward_key,
                    "weights": self.env,  # the preference's one owner: the buffer reads it from the env
                },
            )
        lean = bool(self.cfg.compute.lean_update)
        return make_ddpg(cls, self.env, self.ddpg_config(), stream_seed(self.seed, 22), self.device, lean, **extra)

    def ddpg_config(self):
        """The optimiser's hyper-parameters (``method.ddpg``)."""
        return self.cfg.method.ddpg

    def set_preference(self, preference: np.ndarray) -> None:
        """The preference served from now on (the learner's reward and the relabelling buffer read it)."""
        self.env.preference = np.asarray(preference, dtype=np.float64)

    # -- Algorithm 1 + 2 per block -----------------------------------------
    def _fresh_policy(self, seed: int) -> None:
        """A newly initialised actor-critic with fresh optimisers (Algorithm 2, lines 1-2)."""
        fresh_policy(self.model, seed)

    def _switch(self, preference: np.ndarray, seed: int) -> None:
        """RFPB on the change from the last preference to ``preference``; sets the optimiser's theta'."""
        if self.current is not None:
            self.current.params = {k: v.detach().clone() for k, v in self.model.policy.state_dict().items()}
        chosen = bootstrap(self.store, preference, self.last_preference, self.current)
        self._fresh_policy(seed)
        if chosen is not None:  # Algorithm 2, lines 3-4: initialise from theta'
            self.model.policy.load_state_dict(chosen.params)
        # the new policy's window holds only its own returns under the preference it serves (a bootstrapped
        # policy does not inherit pi's window: those returns were another policy's, under other preferences)
        self.current = Steppingstone(params={}, returns=[], window=self.window, kappa=self.kappa)
        self.last_preference = np.asarray(preference, dtype=np.float64)
        self.set_preference(preference)

    def _learn(self, episodes: int, seed: int) -> list[EpisodeRecord]:
        self.recorder.unwrapped.rebuild()  # same physics history from every checkpoint on
        self.model.env.seed(seed)
        prepare_replay(self.model, self.relabel, self.learning_starts)
        self.recorder.pop()
        learn_episodes(self.model, episodes)
        records = self.recorder.pop()
        scal = [scalarise(r.vector_return, self.last_preference) for r in records]
        self.current.returns = (self.current.returns + scal)[-self.window :]
        return records

    def train_block(self, block: int, episodes: int):
        arm, pref = self.explorer.choose_preference()
        self._switch(pref, stream_seed(self.seed, TRAIN, block, 1))
        records = self._learn(int(episodes), stream_seed(self.seed, TRAIN, block, 2))
        scal = [scalarise(r.vector_return, pref) for r in records]
        info = self.explorer.observe(arm, scal)
        self.log.append({"phase": "train", "block": block, "w1": float(pref[0]), **info})
        return pref, records

    def test_block(self, preference, episodes, block):
        self._switch(np.asarray(preference), stream_seed(self.seed, TEST, block, 1))
        if bool(self.cfg.protocol.test_learning):
            return self._learn(int(episodes), stream_seed(self.seed, TEST, block, 2))
        self.recorder.unwrapped.rebuild()
        self.recorder.pop()
        play(
            self.env,
            deterministic_actor(self.model),
            [stream_seed(self.seed, TEST, block, 3, e) for e in range(episodes)],
        )
        records = self.recorder.pop()
        scal = [scalarise(r.vector_return, self.last_preference) for r in records]
        self.current.returns = (self.current.returns + scal)[-self.window :]
        return records

    # -- checkpoints and the coverage set ------------------------------
    def _members(self) -> dict[str, Steppingstone]:
        out = {region_name(g): s for g, s in self.store.policies.items()}
        if self.current is not None:
            self.current.params = {k: v.detach().clone() for k, v in self.model.policy.state_dict().items()}
            out["current"] = self.current
        return out

    def save(self, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        members = self._members()
        save_policies(folder, {n: s.params for n, s in members.items()})
        meta = {
            "members": {n: {"returns": s.returns} for n, s in members.items()},
            "regions": {region_name(g): list(g) for g in self.store.policies},
            "last_preference": None if self.last_preference is None else self.last_preference.tolist(),
            "log": self.log,
        }
        (folder / "method.json").write_text(json.dumps(meta))
        if self.relabel:
            self.model.replay_buffer.save_arrays(folder / "replay.npz")
        save_state(folder / "explorer", self.explorer.state_dict())

    def load(self, folder: Path) -> None:
        meta = json.loads((folder / "method.json").read_text())
        policies = load_policies(folder)

        def member(n: str) -> Steppingstone:
            return Steppingstone(policies.get(n, {}), list(meta["members"][n]["returns"]), self.window, self.kappa)

        self.store.policies = {tuple(g): member(n) for n, g in meta["regions"].items()}
        self.current = member("current") if "current" in meta["members"] else None
        if self.current is not None:
            self.model.policy.load_state_dict(self.current.params)
        lp = meta["last_preference"]
        self.last_preference = None if lp is None else np.array(lp)
        self.log = meta["log"]
        if self.relabel:
            self.model.replay_buffer.load_arrays(folder / "replay.npz")
        if self.last_preference is not None:
            self.set_preference(self.last_preference)
        self.explorer.load_state_dict(load_state(folder / "explorer"))

    def run_metrics(self) -> dict[str, float]:
        return acting_metrics(self.model)

    def coverage_set(self) -> list[CoverageMember]:
        """The store's policies; acting by the critic over the wheel controls, each keeps its critic too (it is
        the policy: :class:`gim.morl.playback.CandidatesChoice`)."""
        kept = ("actor.", "critic.qf0.") if isinstance(self.model, CriticActing) else ("actor.",)
        return [
            CoverageMember(
                name=region_name(g),
                params={k: v for k, v in s.params.items() if k.startswith(kept)},
                region=list(g),
                beta=s.beta,
            )
            for g, s in self.store.policies.items()
        ]

    @classmethod
    def member_for(cls, members, preference):
        """RFPB's choice (Algorithm 1, :func:`gim.morl.rfpb.bootstrap`) among a finished coverage set's regions,
        scored by the robustness each member was kept with; None when neither its region nor a neighbour's
        holds a policy (the test phase would start afresh)."""
        preference = np.asarray(preference, dtype=np.float64)
        store = PolicyStore(len(preference))
        owner: dict[int, CoverageMember] = {}
        for m in members:
            beta = float(m.beta)
            stone = Steppingstone(dict(m.params or {}), [beta] if np.isfinite(beta) else [])
            store.policies[tuple(int(i) for i in m.region)] = stone
            owner[id(stone)] = m
        chosen = bootstrap(store, preference, None, None)
        return None if chosen is None else owner[id(chosen)]

    def close(self) -> None:
        self.env.close()
