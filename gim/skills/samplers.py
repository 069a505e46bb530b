"""Skill samplers: GIME (competence-based intrinsic motivation) and uniform random.

Both implement :class:`Sampler`: ``choose()`` picks the skill to practise in
this learning cycle, ``update()`` sees every skill's measured success ratio
after it.  A third sampler is one more subclass in this file's style.

GIME (paper, section "Methodology"; its predictive-model table): a predictor
network estimates each skill's success ratio from the skill's one-hot code;
a tabular Q-learner picks the next skill, its state the predictor's current
accuracy ``rho_t`` in bins, its reward the learning progress of the predictor
on the skill just practised: the change of the predictor's error on that skill
between the previous time it was practised and now, each error measured
before the predictor learns from the new measurement.  A skill whose success
is predictable (mastered, or hopeless) earns nothing; one whose success keeps
changing keeps being chosen.

Project choice (the paper leaves it open): GIME practises every skill once,
in a random order, before the Q-learner's choices begin.  The optimistic
initial Q values are meant to do this, but they are per state bin, and a
skill can go untried for a whole run when ``rho_t`` keeps changing bins
(it happened at the default budget: a library with an untrained turn left).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import torch
from torch import nn

from gim.schema import CompetenceProgressConfig as GimeParams  # GIME's parameters: the schema's, one definition


class Sampler(ABC):
    """Chooses which skill the optimiser practises next."""

    def __init__(self, n_skills: int, seed: int) -> None:
        self.n_skills = n_skills
        self.rng = np.random.default_rng(seed)

    @abstractmethod
    def choose(self) -> int:
        """The skill to practise in this cycle."""

    def update(self, skill: int, success: np.ndarray) -> dict[str, float]:
        """Learn from every skill's success ratio measured after practising ``skill``."""
        return {}

    def state_dict(self) -> dict:
        return {"rng": self.rng.bit_generator.state}

    def load_state_dict(self, state: dict) -> None:
        self.rng.bit_generator.state = state["rng"]


class RandomSampler(Sampler):
    """Draws skills uniformly (the paper's baseline)."""

    def choose(self) -> int:
        return int(self.rng.integers(self.n_skills))


def predictor_network(n_inputs: int = 10, dropout: float = 0.35) -> nn.Sequential:
    """The paper's predictive model: Linear(10), ReLU(32), ReLU(16), tanh(8), Linear(1), sigmoid."""
    return nn.Sequential(
        nn.Linear(n_inputs, 32),
        nn.ReLU(),
        nn.Dropout(dropout),
        nn.Linear(32, 16),
        nn.ReLU(),
        nn.Dropout(dropout),
        nn.Linear(16, 8),
        nn.Tanh(),
        nn.Linear(8, 1),
        nn.Sigmoid(),
    )


class GimeSampler(Sampler):
    """Generic intrinsically motivated exploration (GIME)."""

    def __init__(
        self, n_skills: int, seed: int, params: GimeParams | None = None, codes: np.ndarray | None = None
    ) -> None:
        super().__init__(n_skills, seed)
        self.p = params or GimeParams()
        # the predictor's input per arm: a one-hot skill code (or, for the preference explorer, the preference)
        self.codes = torch.eye(n_skills) if codes is None else torch.as_tensor(codes, dtype=torch.float32)
        with torch.random.fork_rng():
            torch.manual_seed(int(seed))
            self.predictor = predictor_network(self.codes.shape[1], self.p.dropout)
        self.optimizer = torch.optim.Adam(self.predictor.parameters(), lr=self.p.lr)
        self.q = np.full((self.p.bins, n_skills), self.p.q_init)  # optimistic: try every skill
        self.last_error = np.full(n_skills, np.nan)  # no progress is measured on a first visit
        self.visits = np.zeros(n_skills, dtype=np.int64)
        self.rho = 0.0  # predictor accuracy, 1 - mean absolute error

    def state(self) -> int:
        """The Q-learner's state: rho_t in ``bins`` equal bins of [0, 1]."""
        return min(self.p.bins - 1, max(0, int(self.rho * self.p.bins)))

    def choose(self) -> int:
        untried = np.flatnonzero(self.visits == 0)
        if untried.size:
            return int(self.rng.choice(untried))
        if self.rng.random() < self.p.epsilon:
            return int(self.rng.integers(self.n_skills))
        row = self.q[self.state()]
        best = np.flatnonzero(row == row.max())
        return int(self.rng.choice(best))

    def predict(self) -> np.ndarray:
        """The predictor's success estimate for every skill (no dropout)."""
        self.predictor.eval()
        with torch.no_grad():
            return self.predictor(self.codes).squeeze(1).numpy().astype(np.float64)

    def _fit(self, success: np.ndarray) -> None:
        known = ~np.isnan(success)
        target = torch.as_tensor(np.clip(success[known], 0.0, 1.0), dtype=torch.float32).unsqueeze(1)
        codes = self.codes[torch.as_tensor(known)]
        self.predictor.train()
        loss_fn = nn.BCELoss()
        with torch.random.fork_rng():
            torch.manual_seed(int(self.rng.integers(2**31)))
            for _ in range(self.p.epochs):
                self.optimizer.zero_grad()
                loss = loss_fn(self.predictor(codes), target)
                loss.backward()
                self.optimizer.step()

    def update(self, skill: int, success: np.ndarray) -> dict[str, float]:
        """``success``: every arm's latest measurement (NaN where none yet; those are not fitted)."""
        s = self.state()
        self.visits[skill] += 1
        error = abs(self.predict()[skill] - success[skill])
        last = self.last_error[skill]
        progress = 0.0 if np.isnan(last) else abs(error - last)  # the intrinsic reward
        self.last_error[skill] = error
        self._fit(success)
        pred = self.predict()
        known = ~np.isnan(success)
        self.rho = float(1.0 - np.mean(np.abs(pred[known] - success[known])))
        s_next = self.state()
        td = progress + self.p.q_gamma * self.q[s_next].max() - self.q[s, skill]
        self.q[s, skill] += self.p.q_alpha * td
        return {"intrinsic_reward": float(progress), "predictor_accuracy": self.rho}

    def state_dict(self) -> dict:
        return {
            **super().state_dict(),
            "predictor": self.predictor.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "q": self.q.tolist(),
            "rho": self.rho,
            "visits": self.visits.tolist(),
            "last_error": [None if np.isnan(e) else float(e) for e in self.last_error],
        }

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.predictor.load_state_dict(state["predictor"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.q = np.array(state["q"], dtype=np.float64)
        self.rho = float(state["rho"])
        self.visits = np.array(state["visits"], dtype=np.int64)
        self.last_error = np.array([np.nan if e is None else e for e in state["last_error"]])


SAMPLERS: dict[str, type[Sampler]] = {"gime": GimeSampler, "random": RandomSampler}


def make_sampler(name: str, n_skills: int, seed: int, **params) -> Sampler:
    """A sampler by name (``gime`` or ``random``)."""
    if name not in SAMPLERS:
        raise ValueError(f"unknown sampler {name!r}; valid: {', '.join(SAMPLERS)}")
    if name == "gime":
        return GimeSampler(n_skills, seed, GimeParams(**params))
    return SAMPLERS[name](n_skills, seed)
