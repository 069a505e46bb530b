"""Metrics as small pure functions over saved results (paper, "Evaluation Criteria")."""

from __future__ import annotations

import numpy as np


def success_ratio_last_cycles(success: np.ndarray, last: int = 10) -> np.ndarray:
    """Each skill's success ratio averaged over the last ``last`` learning cycles.

    ``success`` is (cycles, skills): the success ratio measured after each cycle.
    """
    success = np.asarray(success, dtype=np.float64)
    if success.ndim != 2 or success.shape[0] == 0:
        raise ValueError("success must be a non-empty (cycles, skills) array")
    return success[-int(last) :].mean(axis=0)


def exploration_ratio(sampled: list[int] | np.ndarray, n_skills: int) -> np.ndarray:
    """Times each skill was sampled divided by the number of cycles."""
    sampled = np.asarray(sampled, dtype=np.int64)
    if sampled.size == 0:
        return np.zeros(n_skills)
    return np.bincount(sampled, minlength=n_skills)[:n_skills] / sampled.size


def sum_of_median_rewards(medians: list[float] | np.ndarray) -> float:
    """Per run: the median scalarised test return of each preference, summed over the preferences."""
    return float(np.sum(np.asarray(medians, dtype=np.float64)))


def median_per_preference(scalarised: list[list[float]]) -> np.ndarray:
    """The median of each preference's scalarised test-episode returns."""
    return np.array([float(np.median(r)) for r in scalarised])
