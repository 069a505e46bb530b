"""The one interface every compared method implements, and the episode recorder they share."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from omegaconf import DictConfig

from gim.device import resolve_device
from gim.morl.coverage_set import CoverageMember
from gim.runs import stream_seed
from gim.skills.library import SkillLibrary

#: the random stream ids of a method's training blocks and test blocks (``stream_seed(seed, id, block, ...)``),
#: the same for every method, so that each meets the same draws block by block
TRAIN_STREAM, TEST_STREAM = 1, 2

EPISODE_STREAM = 0x65706973  # separates the protocol episodes' reset seeds from other streams


@dataclass
class EpisodeRecord:
    """One finished episode: its undiscounted vector return, length and the layout it was played on."""

    vector_return: np.ndarray
    length: int
    episode: int = -1  # the protocol episode's index; -1 for a bookkeeping rollout
    layout_moves: int = 0  # non-stationary layout changes before it (0 in the stationary group)
    layout_hash: str = ""  # fingerprint of the object positions
    kind: str = "learn"  # "value_estimate": a deterministic training episode that measures OLS's or TLO's policy


class EpisodeRecorder(gym.Wrapper):
    """Records every finished episode and drives the layout clock (sits right on the scenario env).

    The layout of an episode is a function of the *protocol's* episode
    counter, the same for every method: ``episode`` protocol episodes have
    finished, and the next reset starts protocol episode ``episode``, with the
    reset seed ``stream_seed(run_seed, EPISODE_STREAM, episode)`` whatever seed
    the method passes (so every method's protocol episode ``e`` starts from the
    same pose and draws the same random events).  Inside :meth:`bookkeeping`
    (a method's own value estimates) episodes run on the layout of the last
    protocol episode played, with the method's own seeds, are kept apart and
    never advance the counter; extra resets (SB3 resets on every ``learn()``)
    do not advance it either.
    """

    def __init__(self, env: gym.Env, run_seed: int = 0) -> None:
        super().__init__(env)
        self.run_seed = int(run_seed)
        self.episode = 0  # protocol episodes finished so far
        self.bookkeeping_episodes = 0  # bookkeeping rollouts finished so far
        self.finished: list[EpisodeRecord] = []
        self.finished_bookkeeping: list[EpisodeRecord] = []
        self._bookkeeping = False
        self._ret: np.ndarray | None = None
        self._len = 0

    def reset(self, **kwargs):
        self._ret, self._len = None, 0  # an unfinished episode is dropped
        if self._bookkeeping:
            self.unwrapped.layout_episode = max(self.episode - 1, 0)
        else:
            self.unwrapped.layout_episode = self.episode
            kwargs["seed"] = stream_seed(self.run_seed, EPISODE_STREAM, self.episode)
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, r, terminated, truncated, info = self.env.step(action)
        self._ret = np.array(r, dtype=np.float64) if self._ret is None else self._ret + r
        self._len += 1
        if terminated or truncated:
            u = self.unwrapped
            rec = EpisodeRecord(self._ret, self._len, -1, int(u.layout_moves), str(u.layout_hash))
            if self._bookkeeping:
                self.finished_bookkeeping.append(rec)
                self.bookkeeping_episodes += 1
            else:
                rec.episode = self.episode
                self.finished.append(rec)
                self.episode += 1
            self._ret, self._len = None, 0
        return obs, r, terminated, truncated, info

    @contextmanager
    def bookkeeping(self) -> Iterator[None]:
        """Episodes played inside are a method's own rollouts: current layout, not protocol episodes."""
        self._bookkeeping, self._ret, self._len = True, None, 0
        try:
            yield
        finally:
            self._bookkeeping, self._ret, self._len = False, None, 0

    def skip(self, episodes: int) -> None:
        """Advance the protocol's clock without playing (a floor's training phase: it learns nothing)."""
        self.episode += int(episodes)

    def pop(self) -> list[EpisodeRecord]:
        out, self.finished = self.finished, []
        return out

    def pop_bookkeeping(self) -> list[EpisodeRecord]:
        out, self.finished_bookkeeping = self.finished_bookkeeping, []
        return out


class Method(ABC):
    """A MORL method: builds a coverage set in the training phase, serves preferences in testing.

    The protocol calls ``train_block(b, episodes)`` for every training block
    (the same blocks for every method: ``protocol.episodes_per_preference``
    episodes each, the last one shorter, ``protocol.train_episodes`` in all),
    then ``test_block(preference, episodes, b)`` for each test preference; it
    checkpoints with ``save``/``load`` between blocks.  A block must return
    exactly ``episodes`` protocol episodes.  ``learns = False`` marks a floor:
    its training phase is skipped (the layout clock still advances).
    """

    name: str = ""
    uses_skills: bool = False
    #: the importable packages it needs beyond the project's own (an optional extra), checked before a run starts
    requires: tuple[str, ...] = ()
    install: str = ""  # how to get them (said in the error when one is missing)
    #: whether ``gim morl show`` and :class:`~gim.morl.coverage_set.CoverageSetAgent` can play its members
    #: (SB3 actors under ``actor.``)
    plays_back: bool = True
    learns: bool = True
    #: what a coverage-set member's name means, said beside it in a clip's title (e.g. RFPB's region)
    member_legend: str = ""

    def __init__(
        self,
        cfg: DictConfig,
        env: gym.Env,
        seed: int,
        library: SkillLibrary | None = None,
        device: str | None = None,
    ) -> None:
        self.cfg = cfg
        self.seed = int(seed)
        self.library = library
        #: the torch device its networks live on: the one the driver resolved (``gim morl run`` resolves it once,
        #: with the worker's torch threads); from ``compute.device`` when the method is built on its own
        self.device = device if device is not None else resolve_device(cfg.compute)
        self.recorder = EpisodeRecorder(env, self.seed)
        self.n_objectives = int(env.unwrapped.reward_space.shape[0])

    def write_records(self, folder) -> None:
        """Method-specific records for the finished run's folder (none by default)."""

    def run_metrics(self) -> dict[str, float]:
        """Method-specific metrics of the finished run (``summary.json``'s ``method_metrics`` and MLflow)."""
        return {}

    @abstractmethod
    def train_block(self, block: int, episodes: int) -> tuple[np.ndarray, list[EpisodeRecord]]:
        """One training block of ``episodes`` episodes; returns the preference it trained on and its episodes."""

    @abstractmethod
    def test_block(self, preference: np.ndarray, episodes: int, block: int) -> list[EpisodeRecord]:
        """Serve ``preference`` for ``episodes`` episodes; returns them."""

    @abstractmethod
    def save(self, folder: Path) -> None:
        """Write everything needed to continue after this block."""

    @abstractmethod
    def load(self, folder: Path) -> None:
        """Read what ``save`` wrote."""

    @abstractmethod
    def coverage_set(self) -> list[CoverageMember]:
        """The policies it learned."""

    @classmethod
    def acting_objective(cls, member: CoverageMember, cfg):
        """How a member acting by its critic over continuous actions scores its candidates, from the critic's
        outputs (batch x outputs): None, the critic's one value (TLO: its thresholded objective)."""
        return None

    @classmethod
    def member_for(cls, members: list[CoverageMember], preference: np.ndarray) -> CoverageMember | None:
        """The member of a finished coverage set that serves ``preference``, by the method's own test rule
        (here: ``max w . V`` over the members' ``value``); None when no member serves it."""
        return best_by_value(members, preference, lambda m: m.value)

    def close(self) -> None:
        self.recorder.close()


class Floor(Method):
    """A method that learns nothing (a floor of the comparison): no training phase, no coverage set."""

    learns = False

    def train_block(self, block: int, episodes: int):
        raise NotImplementedError("a floor has no training phase; the protocol skips it")

    def save(self, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)

    def load(self, folder: Path) -> None:
        pass

    def coverage_set(self) -> list[CoverageMember]:
        return []

    def random_block(self, top: gym.Env, draw: Callable[[np.random.Generator], Any], block: int, episodes: int):
        """A floor's test block: the world rebuilt, every action ``draw(rng)`` from the block's own stream,
        through ``top`` (the recorder, or a skill execution over it), on the block's episode seeds."""
        rng = np.random.default_rng(stream_seed(self.seed, TEST_STREAM, block))
        self.recorder.unwrapped.rebuild()
        self.recorder.pop()
        play(top, lambda obs: draw(rng), [stream_seed(self.seed, TEST_STREAM, block, e) for e in range(episodes)])
        return self.recorder.pop()


def serve_and_adapt(agent, preference, params, value, block_seed: tuple, episodes: int, learning: bool):
    """OLS's and TLO's test block for the member they serve (``params``, its estimate ``value``): the agent
    starts from the member; without test learning it plays deterministically; with it, it learns online and the
    block's mean vector return is given back when the adapted policy keeps (:func:`keeps_adapted`).  Returns
    the records and that mean (None when the member stays as it was)."""
    agent.start(preference, params, block_seed)
    if not learning:
        return agent.evaluate(int(episodes), bookkeeping=False), None
    records = agent.learn(int(episodes))
    returns = [r.vector_return for r in records]
    return records, (np.mean(returns, axis=0) if keeps_adapted(preference, returns, value) else None)


def best_by_value(members, preference, value: Callable[[Any], Any] = lambda m: m["value"]):
    """``argmax_m w . V(m)`` (the first on a tie; None for no members): how OLS and TLO serve a preference."""
    w = np.asarray(preference, dtype=np.float64)
    return max(members, key=lambda m: float(np.dot(w, value(m))), default=None)


def estimate_split(episodes: int, estimate_episodes: int) -> int:
    """How many of a training block's ``episodes`` are deterministic value-estimate episodes (OLS, TLO):
    ``protocol.eval_episodes``, but at least one episode of the block learns."""
    return max(0, min(int(estimate_episodes), int(episodes) - 1))


def keeps_adapted(preference, test_returns: list[np.ndarray], estimate) -> bool:
    """OLS's and TLO's test-phase write-back rule: the member adapted online in a test block replaces the member
    it came from when its mean test return under the served weight is at least the member's estimate there."""
    w = np.asarray(preference, dtype=np.float64)
    if not test_returns:
        return False
    return float(np.dot(w, np.mean(test_returns, axis=0))) >= float(np.dot(w, np.asarray(estimate, dtype=np.float64)))


def play(env: gym.Env, act: Callable[[np.ndarray], np.ndarray], seeds: list[int]) -> None:
    """One episode per seed with ``act(obs)``; the recorder under ``env`` keeps what they return."""
    for s in seeds:
        obs, _ = env.reset(seed=int(s))
        done = False
        while not done:
            obs, _, terminated, truncated, _ = env.step(act(obs))
            done = terminated or truncated


def fresh_policy(model, seed: int) -> None:
    """A newly initialised actor-critic with fresh optimisers for ``model`` (Algorithm 2, lines 1-2): the random
    streams seeded (the global ones and the action space's own), then the policy built as SB3 builds it in
    ``_setup_model`` (its private ``_create_aliases`` points ``actor``, ``critic`` and their targets at it)."""
    model.set_random_seed(seed)
    model.policy = model.policy_class(
        model.observation_space, model.action_space, model.lr_schedule, **model.policy_kwargs
    ).to(model.device)
    model._create_aliases()
