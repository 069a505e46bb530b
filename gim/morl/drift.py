"""Concept-drift detection on what the agent sees (the paper's future work; the project's extension).

Two kinds of stream, one value per protocol episode:

- **observations**: a summary of the episode's observations, one stream per
  feature: the mean camera depth seen from the start pose (the same view in
  every episode of a layout, up to the start's heading jitter), the mean of
  the 16 proximity readings, and for each object class the share of camera
  columns that saw it (``OBJECT_CLASSES``);
- **returns**: the served policy's scalarised return ``P . R``, one stream per
  preference region of RFPB (the region of the preference served).

Each stream has its own detector from ``river.drift`` (``ADWIN`` or
``PageHinkley``; nothing here is a hand-written detector).  Every value is
in [0, 1] when it reaches a detector (ADWIN's cut bound assumes values in a
unit range: a stream of raw returns, of scale 100, would alarm on noise):
the observation features are shares and normalised readings, the returns
are scaled by the running range of all returns seen so far (as the
preference explorer scales them) or, with ``drift.return_scale=preference``,
standardised against the earlier returns at the same preference
(:func:`standardised_return`), so that a region's stream no longer jumps when
the block's preference changes.  A return stream
raises an alarm only on a *drop* of its mean (a policy that gets better is
learning, not drifting); an observation stream on any change.
:class:`DriftMonitor` is pure bookkeeping: what an alarm does to GIM-MORL is
in :mod:`gim.morl.methods.gim_morl_drift`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: earlier returns at a preference needed before its returns are standardised (a mean and a spread)
MIN_PREFERENCE_HISTORY = 2
#: the smallest spread a standardised return divides by, as a share of the running range of every return
SPREAD_FLOOR = 0.05


def standardised_return(value: float, earlier: list[float], floor: float) -> float | None:
    """A return against the earlier returns at the same preference, in [0, 1]: the normal CDF of its z-score
    ``(value - mean) / max(sd, floor)`` (``sd`` with one degree of freedom); None while fewer than
    ``MIN_PREFERENCE_HISTORY`` earlier returns are known.  0.5 is the preference's usual return, near 0 a
    return far below it."""
    if len(earlier) < MIN_PREFERENCE_HISTORY:
        return None
    x = np.asarray(earlier, dtype=float)
    spread = max(float(np.std(x, ddof=1)), float(floor), 1e-12)
    z = (float(value) - float(np.mean(x))) / spread
    return 0.5 * (1.0 + math.erf(z / math.sqrt(2.0)))


def preference_key(preference) -> tuple[float, ...]:
    """A preference as a dictionary key (rounded to 6 decimals: 0.7 and 0.30000000000000004 are one key)."""
    return tuple(round(float(p), 6) for p in preference)


def detector_kind(cfg: Any) -> str:
    return str(getattr(cfg.detector, "value", cfg.detector))


def make_detector(cfg: Any, mode: str = "both"):
    """A river detector from ``method.drift`` (``detector``: none | adwin | page_hinkley); None for none.

    ``mode`` (Page-Hinkley only): ``down`` detects decreases of the mean only, ``both`` any change."""
    kind = detector_kind(cfg)
    if kind == "none":
        return None
    from river import drift

    if kind == "adwin":
        return drift.ADWIN(
            delta=float(cfg.adwin_delta),
            clock=int(cfg.adwin_clock),
            min_window_length=int(cfg.min_window),
            grace_period=int(cfg.grace_period),
        )
    if kind == "page_hinkley":
        return drift.PageHinkley(
            min_instances=int(cfg.grace_period),
            delta=float(cfg.ph_delta),
            threshold=float(cfg.ph_threshold),
            mode=mode,
        )
    raise ValueError(f"unknown drift detector '{kind}'")


class StreamLevel:
    """The level of a detector's stream, through river's public API: ADWIN's ``estimation`` (its window's
    mean); for Page-Hinkley, which keeps its running mean private, the same ``river.stats.Mean`` kept beside
    it, started afresh where Page-Hinkley starts afresh (the update after a detection)."""

    def __init__(self, detector) -> None:
        from river import stats

        self.detector = detector
        self.mean = None if hasattr(detector, "estimation") else stats.Mean()

    def get(self) -> float:
        if self.mean is None:
            return float(self.detector.estimation)
        return float(self.mean.get())

    def update(self, x: float) -> None:
        """Feed ``x`` to the detector (and to the mean beside it)."""
        if self.mean is not None:
            if self.detector.drift_detected:
                from river import stats

                self.mean = stats.Mean()
            self.mean.update(x)
        self.detector.update(x)


@dataclass
class Alarm:
    """One detection: the protocol episode it came after, the stream, and the detector's statistic."""

    episode: int
    stream: str  # "obs:<feature>" or "return:<region>"
    statistic: float  # the stream's level after the detection (ADWIN: the mean of the window it kept)
    before: float  # the level just before the detection
    regions: tuple[str, ...] = ()  # the preference regions it affects (all, for an observation alarm)

    def as_dict(self) -> dict:
        return {
            "episode": self.episode,
            "stream": self.stream,
            "statistic": self.statistic,
            "before": self.before,
            "regions": list(self.regions),
        }


def observation_features(sonar_means: np.ndarray, class_shares: np.ndarray, classes: tuple[str, ...]) -> dict:
    """An episode's observation summary as named features (the observation streams)."""
    out = {"sonar_mean": float(np.mean(sonar_means))}
    out.update({f"camera_{c}": float(s) for c, s in zip(classes, class_shares, strict=True)})
    return out


class EpisodeSummary:
    """Accumulates one episode's observations step by step; :meth:`features` gives its summary: the mean proximity
    reading, each object class's share of camera columns, and the share of steps in which any scenario object (a
    class other than wall and obstacle) was in view."""

    def __init__(self) -> None:
        from gim.envs.sim import OBJECT_CLASSES

        self.classes = OBJECT_CLASSES
        self._objects = np.array([c not in ("wall", "obstacle") for c in OBJECT_CLASSES])
        self.clear()

    def clear(self) -> None:
        self._sonar: list[float] = []
        self._shares = np.zeros(len(self.classes))
        self._in_view = 0
        self._n = 0

    def add(self, sensors: np.ndarray, cls: np.ndarray) -> None:
        cls = np.asarray(cls)
        counts = np.bincount(cls[cls >= 0], minlength=len(self.classes))[: len(self.classes)]
        self._sonar.append(float(np.mean(sensors)))
        self._shares += counts / max(len(cls), 1)
        self._in_view += bool(counts[self._objects].any())
        self._n += 1

    def features(self) -> dict[str, float]:
        n = max(self._n, 1)
        out = observation_features(np.array(self._sonar or [1.0]), self._shares / n, self.classes)
        out["objects_in_view"] = self._in_view / n
        return out


class DriftMonitor:
    """A detector per stream; ``observe_*`` feed one episode's values and return the alarms they raised."""

    def __init__(self, cfg: Any, regions: tuple[str, ...]) -> None:
        self.cfg = cfg
        self.regions = tuple(regions)
        self.streams = str(getattr(cfg.streams, "value", cfg.streams))
        self.detectors: dict[str, StreamLevel] = {}  # per stream: its detector and its level
        self.alarms: list[Alarm] = []
        self.lo, self.hi = np.inf, -np.inf  # the running range of the returns
        scale = getattr(cfg, "return_scale", "range")
        self.return_scale = str(getattr(scale, "value", scale))
        # per preference: its returns since the last alarm on its region, and that region
        self.at_preference: dict[tuple[float, ...], list[float]] = {}
        self.region_of_preference: dict[tuple[float, ...], str] = {}

    def scaled_return(self, value: float) -> float:
        """A return in [0, 1] of the running range of every return seen (0.5 while the range is empty)."""
        self.lo, self.hi = min(self.lo, value), max(self.hi, value)
        return 0.5 if self.hi <= self.lo else float((value - self.lo) / (self.hi - self.lo))

    @property
    def enabled(self) -> bool:
        return detector_kind(self.cfg) != "none"

    def _feed(self, stream: str, value: float, episode: int, regions: tuple[str, ...], drops_only: bool):
        if not self.enabled or not np.isfinite(value):
            return None
        level = self.detectors.get(stream)
        if level is None:
            level = self.detectors[stream] = StreamLevel(make_detector(self.cfg, "down" if drops_only else "both"))
        before = level.get()
        level.update(float(value))
        if not level.detector.drift_detected:
            return None
        after = level.get()
        if drops_only and detector_kind(self.cfg) == "adwin" and not (after < before):
            return None  # ADWIN is two-sided: a rise of the returns is learning
        alarm = Alarm(int(episode), stream, after, before, regions)
        self.alarms.append(alarm)
        return alarm

    def observe_observations(self, features: dict[str, float], episode: int) -> list[Alarm]:
        if self.streams not in ("both", "observations"):
            return []
        watched = list(getattr(self.cfg, "features", None) or [])  # empty: every feature
        items = [(k, v) for k, v in features.items() if not watched or k in watched]
        out = [self._feed(f"obs:{k}", float(np.clip(v, 0.0, 1.0)), episode, self.regions, False) for k, v in items]
        alarms = [a for a in out if a is not None]
        for a in alarms:
            self.forget_preferences(a.regions)
        return alarms

    def preference_scaled_return(self, value: float, preference) -> float | None:
        """:func:`standardised_return` against the earlier returns at ``preference`` (then remembered); the
        spread's floor is ``SPREAD_FLOOR`` of the running range of every return seen."""
        key = preference_key(preference)
        earlier = self.at_preference.setdefault(key, [])
        self.scaled_return(value)  # the running range, for the floor
        floor = SPREAD_FLOOR * (self.hi - self.lo) if self.hi > self.lo else 0.0
        out = standardised_return(value, earlier, floor)
        earlier.append(float(value))
        return out

    def observe_return(self, region: str, value: float, episode: int, preference=None) -> list[Alarm]:
        """Feed the served policy's return of one episode to its region's stream (``preference``, the one served,
        is needed with ``return_scale=preference``; nothing is fed until it has enough earlier returns)."""
        if self.streams not in ("both", "returns"):
            return []
        if self.return_scale == "preference":
            if preference is None:
                raise ValueError("return_scale=preference needs the preference each return was served at")
            self.region_of_preference[preference_key(preference)] = region
            x = self.preference_scaled_return(float(value), preference)
            if x is None:
                return []
        else:
            x = self.scaled_return(float(value))
        a = self._feed(f"return:{region}", x, episode, (region,), True)
        if a is None:
            return []
        self.forget_preferences(a.regions)
        return [a]

    def forget_preferences(self, regions) -> None:
        """After an alarm on ``regions``: their preferences' returns are the old regime's, so standardising starts
        afresh there (``return_scale=preference``; replayed alike on resume, since the same values raise the same
        alarms)."""
        for key, region in self.region_of_preference.items():
            if region in regions:
                self.at_preference[key] = []

    def reset_stream(self, stream: str) -> None:
        """Forget a stream's history (after its alarm was acted on, the new regime starts afresh)."""
        self.detectors.pop(stream, None)


def detection_delays(moves: list[int], alarms: list[int], horizon: int) -> tuple[list[int], int]:
    """Per true change (the first protocol episode of a new layout), the episodes to the first alarm at or after
    it and before the next change (or ``horizon`` episodes after it); returns (delays, missed changes)."""
    delays, missed = [], 0
    ends = [*moves[1:], None] if moves else []
    for m, nxt in zip(moves, ends, strict=True):
        stop = m + horizon if nxt is None else min(nxt, m + horizon)
        hit = [a for a in alarms if m <= a < stop]
        if hit:
            delays.append(int(hit[0] - m))
        else:
            missed += 1
    return delays, missed


#: episodes after a move within which an alarm counts as its detection in the permutation test
SHIFT_WINDOW = 10


def circular_shift_p(moves: list[int], alarms: list[int], horizon: int, episodes: int) -> tuple[int, float, list[int]]:
    """Are the alarms tied to the moves?  The circular-shift permutation test.

    The statistic is the number of moves with an alarm within ``horizon`` episodes after them
    (:func:`detection_delays`); ``horizon`` must be short against the gap between moves (the report uses
    ``SHIFT_WINDOW``), or every alarm detects some move wherever it falls and the test has no power.  Its null
    distribution: the same alarm sequence shifted circularly by every offset ``0 .. episodes - 1`` (alarm ``a``
    to ``(a + o) mod episodes``), which keeps the alarms' number and spacing and breaks only their timing
    relative to the moves.  Returns (detected, p, the statistic at every offset); ``p`` = the share of offsets
    detecting at least as many moves (offset 0 included, so ``p >= 1 / episodes``); 1 without moves or alarms.
    """
    n = int(episodes)
    if not moves or not alarms or n < 1:
        return 0, 1.0, []
    observed = len(detection_delays(moves, alarms, horizon)[0])
    null = [len(detection_delays(moves, sorted((a + o) % n for a in alarms), horizon)[0]) for o in range(n)]
    return observed, float(np.mean([x >= observed for x in null])), null


def pooled_shift_p(nulls: list[list[int]], observed: list[int], draws: int = 4000, seed: int = 0) -> float:
    """The circular-shift test over several runs: the total detected under independent random shifts per run
    (Monte Carlo, ``draws`` draws of a fixed generator), ``p = (1 + #{total >= observed total}) / (1 + draws)``."""
    nulls = [np.asarray(x) for x in nulls if len(x)]
    if not nulls:
        return 1.0
    rng = np.random.default_rng(seed)
    total = sum(int(o) for o in observed)
    sims = sum(x[rng.integers(0, len(x), size=draws)] for x in nulls)
    return float((1 + np.sum(sims >= total)) / (1 + draws))


def agent_delays(moves: list[int], alarms: list[int], horizon: int, block_starts: list[int]) -> list[int]:
    """Per detected move, the episodes until the agent acted on its first alarm: alarms are handled when a block
    ends, so the agent acts at the first block that starts after the alarm's episode."""
    out = []
    ends = [*moves[1:], None] if moves else []
    starts = sorted(int(b) for b in block_starts)
    for m, nxt in zip(moves, ends, strict=True):
        stop = m + horizon if nxt is None else min(nxt, m + horizon)
        hit = [a for a in alarms if m <= a < stop]
        if hit:
            later = [b for b in starts if b > hit[0]]
            if later:
                out.append(int(later[0] - m))
    return out


def false_alarms_per_100(alarms: list[int], episodes: int) -> float:
    """Alarms per 100 episodes in a world that did not change (the stationary group)."""
    return 100.0 * len(alarms) / max(int(episodes), 1)
