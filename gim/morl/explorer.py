"""The intrinsically motivated preference explorer (IM-MORL's, reused by GIM-MORL).

Candidate preferences ``w1 in {0, 0.1, ..., 1}`` (``w2 = 1 - w1``).  A
predictor network estimates the coverage set's normalised scalarised return
at a preference; a Q-learner picks the next preference with the predictor's
learning progress as its reward, so preferences whose performance is still
unpredictable are explored more.  It is the competence-progress machinery of
GIME (``gim.skills.samplers.GimeSampler``) with preferences as its arms and
the preference vector as the predictor's input.
"""

from __future__ import annotations

import numpy as np

from gim.skills.samplers import GimeParams, GimeSampler


def candidate_preferences(n_objectives: int = 2, step: float = 0.1) -> np.ndarray:
    """The explorer's arms: ``w1`` on a grid of ``step``, the rest of the weight on ``w2``."""
    if n_objectives != 2:
        raise ValueError("the preference explorer is defined for two objectives")
    w1 = np.round(np.arange(0.0, 1.0 + 1e-9, step), 10)
    return np.stack([w1, 1.0 - w1], axis=1)


class PreferenceExplorer(GimeSampler):
    """Chooses the preference of the next training block."""

    def __init__(self, seed: int, params: GimeParams | None = None, step: float = 0.1) -> None:
        self.preferences = candidate_preferences(2, step)
        super().__init__(len(self.preferences), seed, params, codes=self.preferences)
        self.latest = np.full(len(self.preferences), np.nan)  # last normalised return per preference
        self.lo, self.hi = np.inf, -np.inf  # the running range of scalarised returns

    def choose_preference(self) -> tuple[int, np.ndarray]:
        i = self.choose()
        return i, self.preferences[i]

    def normalise(self, value: float) -> float:
        if not np.isfinite(self.lo) or self.hi <= self.lo:
            return 0.5
        return float(np.clip((value - self.lo) / (self.hi - self.lo), 0.0, 1.0))

    def observe(self, arm: int, scalarised_returns: list[float]) -> dict[str, float]:
        """Learn from a block's scalarised episode returns at preference ``arm``."""
        for r in scalarised_returns:
            self.lo, self.hi = min(self.lo, r), max(self.hi, r)
        self.latest[arm] = self.normalise(float(np.mean(scalarised_returns)))
        return self.update(arm, self.latest)

    def forget(self, arms: list[int]) -> None:
        """Start ``arms`` afresh (the drift method's alarm over their region): Q-values at their initial value,
        no prediction error, no visit, no latest return."""
        self.q[:, arms] = self.p.q_init
        self.last_error[arms] = np.nan
        self.visits[arms] = 0
        self.latest[arms] = np.nan

    def state_dict(self) -> dict:
        return {
            **super().state_dict(),
            "latest": [None if np.isnan(v) else float(v) for v in self.latest],
            "lo": self.lo,
            "hi": self.hi,
        }

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.latest = np.array([np.nan if v is None else v for v in state["latest"]])
        self.lo, self.hi = float(state["lo"]), float(state["hi"])
