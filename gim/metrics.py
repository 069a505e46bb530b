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


def normalised_score(method: float, best_floor: float, ceiling: float) -> float:
    """``(method - best floor) / (ceiling - best floor)``: 0 at the better floor, 1 at the oracle (nan when the
    oracle is not above the floor)."""
    span = float(ceiling) - float(best_floor)
    return float((float(method) - float(best_floor)) / span) if np.isfinite(span) and span > 0 else float("nan")


def preference_response(preferences: np.ndarray, points: np.ndarray) -> float:
    """Per run: whether its behaviour follows the preference.  For each objective, Spearman's rank correlation
    between the test preferences' weight on it and the run's mean test return on it (``points``: a row per test
    preference); the mean over the objectives.  1: the more weight an objective gets, the more of it the run
    gathers; 0: returns that do not follow the preference.  An objective whose weights or returns do not vary counts
    0 (no rank order to follow)."""
    from scipy.stats import spearmanr

    w = np.atleast_2d(np.asarray(preferences, dtype=np.float64))
    r = np.atleast_2d(np.asarray(points, dtype=np.float64))
    if w.shape != r.shape:
        raise ValueError(f"preferences {w.shape} and points {r.shape} differ in shape")
    rho = []
    for k in range(w.shape[1]):
        wk, rk = w[:, k], np.round(r[:, k], 9)  # a return differing by rounding error is a tie
        rho.append(0.0 if np.ptp(wk) == 0 or np.ptp(rk) == 0 else float(spearmanr(wk, rk).statistic))
    return float(np.mean(rho))


def nondominated(points: np.ndarray) -> np.ndarray:
    """The non-dominated rows of ``points`` (every objective maximised)."""
    import moocore

    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    if pts.size == 0:
        return pts.reshape(0, pts.shape[-1] if pts.ndim == 2 else 0)
    return pts[moocore.is_nondominated(pts, maximise=True)]


def hypervolume(points: np.ndarray, reference: np.ndarray) -> float:
    """Hypervolume (every objective maximised) of ``points`` against ``reference``, with moocore.

    Points that do not strictly dominate the reference point add nothing.
    """
    import moocore

    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    ref = np.asarray(reference, dtype=np.float64)
    if pts.size == 0:
        return 0.0
    pts = pts[np.all(pts > ref, axis=1)]
    if len(pts) == 0:
        return 0.0
    return float(moocore.hypervolume(pts, ref=ref, maximise=True))


def normalising_hypervolume(points_by_run: dict, reference: np.ndarray) -> float:
    """The hypervolume of the union of all runs' points: the denominator of the normalised hypervolume."""
    union = np.vstack([np.atleast_2d(p) for p in points_by_run.values()])
    return hypervolume(nondominated(union), reference)


def normalised_hypervolumes(points_by_run: dict, reference: np.ndarray) -> dict:
    """Each run's hypervolume over that of the union of all runs' points (same scenario and group).

    ``points_by_run`` maps a run key (e.g. (method, seed)) to its points: the
    ten preferences' mean vector returns.  Each run's points are reduced to
    their non-dominated set first.
    """
    total = normalising_hypervolume(points_by_run, reference)
    if total <= 0:
        return {k: 0.0 for k in points_by_run}
    return {k: hypervolume(nondominated(p), reference) / total for k, p in points_by_run.items()}


# -- a run's front, as MORL-Baselines logs it (morl_baselines.common.performance_indicators) --------------------
def front_of(points: np.ndarray) -> np.ndarray:
    """A run's front: its distinct non-dominated vector returns (MORL-Baselines' ``filter_pareto_dominated``)."""
    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    if pts.size == 0:
        return pts
    return nondominated(np.unique(pts, axis=0))


def sparsity(front: np.ndarray) -> float:
    """PGMORL's sparsity as MORL-Baselines computes it: per objective, the sum of squared gaps between the sorted
    values, summed over objectives and divided by ``len(front) - 1`` (0 for fewer than 2 points)."""
    f = np.atleast_2d(np.asarray(front, dtype=np.float64))
    if len(f) < 2:
        return 0.0
    return float(sum(np.sum(np.square(np.diff(np.sort(f[:, d])))) for d in range(f.shape[1])) / (len(f) - 1))


def expected_utility(front: np.ndarray, weights: np.ndarray) -> float:
    """The mean over ``weights`` of the best linear utility ``max_v w . v`` in the front."""
    f = np.atleast_2d(np.asarray(front, dtype=np.float64))
    w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
    return float(np.mean(np.max(w @ f.T, axis=1)))


def front_metrics(points: np.ndarray, weights: np.ndarray, reference: np.ndarray) -> dict[str, float]:
    """Hypervolume (against the scenario's reference point), expected utility, sparsity and cardinality of a run's
    front, by MORL-Baselines' definitions.  The expected utility's weights are the run's test preferences (the
    issue's choice; MORL-Baselines' own logging uses 50 equally spaced weights)."""
    f = front_of(points)
    ref = np.asarray(reference, dtype=np.float64).reshape(-1)
    usable = f.ndim == 2 and len(ref) == f.shape[1]  # a reference of the wrong length: no hypervolume, no crash
    return {
        "hypervolume": hypervolume(f, ref) if usable else float("nan"),
        "expected_utility": expected_utility(f, weights),
        "sparsity": sparsity(f),
        "cardinality": float(len(f)),
    }
