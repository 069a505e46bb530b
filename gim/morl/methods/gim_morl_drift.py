"""Drift-aware GIM-MORL (the paper's future work; the project's extension, not the paper's method).

GIM-MORL plus :class:`gim.morl.drift.DriftMonitor` on two kinds of stream
(each protocol episode's observation summary; the served policy's scalarised
return per preference region).  An alarm on a region (a return stream), or
on every region (an observation stream: the world looks different):

1. the robustness windows of the affected regions are emptied (the stored
   steppingstone's and, if it serves there, the current policy's), so beta is
   recomputed on returns from after the drift;
2. the preference explorer's competence-progress estimates of the
   preferences in those regions are reset (Q-values, last error, visits), so
   it revisits them first;
3. a region whose policy, once it has ``drift.recheck`` post-alarm returns, is
   less robust than its stored policy was before the alarm has lost its
   robustness: it is not stored back, and RFPB bootstraps that region again
   (from a neighbour, or afresh over the skill library);
4. each alarm is recorded (``drift.json`` in the run folder: protocol episode,
   stream, the detector's level before and after, regions).

``method.drift.detector=none`` is the paper's GIM-MORL exactly.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from gim.envs.wrappers import scalarise
from gim.morl.drift import Alarm, DriftMonitor, EpisodeSummary
from gim.morl.methods.gim_morl import GIMMORL
from gim.morl.rfpb import region_name


class ObservationStream(gym.Wrapper):
    """Per finished episode: the mean camera depth seen from the start pose (the start is the same in every
    episode up to a small heading jitter, so this changes with the layout) and :class:`EpisodeSummary`'s
    features (proximity, camera class shares, objects in view)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.summary = EpisodeSummary()
        self.finished: list[dict[str, float]] = []
        self._start: dict[str, float] = {}

    def reset(self, **kwargs):
        self.summary.clear()
        out = self.env.reset(**kwargs)
        u = self.env.unwrapped
        frame = u.last_frame  # the view from the start pose: the same within a layout
        self._start = {"start_depth": float(np.mean(frame.depth)) / u.camera.max_depth} if frame is not None else {}
        return out

    def step(self, action):
        out = self.env.step(action)
        u = self.env.unwrapped
        self.summary.add(u.last_sensors, u.last_frame.cls)
        if out[2] or out[3]:
            self.finished.append({**self._start, **self.summary.features()})
            self.summary.clear()
        return out

    def pop(self) -> list[dict[str, float]]:
        out, self.finished = self.finished, []
        return out


class DriftAwareGIMMORL(GIMMORL):
    """GIM-MORL whose alarms reopen the preference regions the world's change affected."""

    name = "gim_morl_drift"

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        super().__init__(cfg, env, seed, library, device)
        self.drift_cfg = cfg.method.drift
        self.region_of_name = {region_name(g): g for g in self.store.order}
        self.monitor = DriftMonitor(self.drift_cfg, tuple(self.region_of_name))
        self.pre_drift_beta: dict[str, float] = {}  # region -> its stored policy's beta before the alarm
        self.history: list[dict] = []  # every value fed to the detectors, in order (to rebuild them on resume)
        self.events: list[dict] = []  # alarms and what they did

    def make_env(self):
        self.obs_stream = ObservationStream(self.recorder)
        return self.skill_execution(self.obs_stream)

    # -- the streams ------------------------------------------------------
    def _learn(self, episodes: int, seed: int):
        self.obs_stream.pop()
        records = super()._learn(episodes, seed)
        summaries = self.obs_stream.pop()
        region = region_name(self.store.region_of(self.last_preference))
        values = [scalarise(r.vector_return, self.last_preference) for r in records]
        preference = [float(p) for p in self.last_preference]
        for k, (rec, feats) in enumerate(zip(records, summaries, strict=True)):
            self.history.append(
                {"episode": rec.episode, "region": region, "preference": preference, "return": values[k], "obs": feats}
            )
            alarms = self.monitor.observe_observations(feats, rec.episode)
            alarms += self.monitor.observe_return(region, values[k], rec.episode, preference)
            for a in alarms:
                self._act(a, post_alarm=values[k:])
        return records

    def _act(self, alarm: Alarm, post_alarm: list[float] = ()) -> None:
        """Empty the affected regions' windows and reset the explorer there (points 1 and 2).

        The current policy keeps the returns of this block's episodes from the alarm's on (``post_alarm``): they
        are the new regime's, and an empty window would let RFPB prefer the stored policy by a tie at -inf."""
        current_region = region_name(self.store.region_of(self.last_preference))
        for name in alarm.regions:
            g = self.region_of_name[name]
            stored = self.store.policies.get(g)
            if stored is not None:
                if np.isfinite(stored.beta):
                    self.pre_drift_beta[name] = stored.beta
                stored.returns = []
            if name == current_region and self.current is not None:
                if name not in self.pre_drift_beta and np.isfinite(self.current.beta):
                    self.pre_drift_beta[name] = self.current.beta
                self.current.returns = list(post_alarm)[-self.window :]
            self.explorer.forget([i for i, p in enumerate(self.explorer.preferences) if self.store.region_of(p) == g])
        self.events.append({"event": "alarm", **alarm.as_dict()})

    def _switch(self, preference: np.ndarray, seed: int) -> None:
        """Point 3: an outgoing policy that lost its robustness after an alarm is not stored back."""
        if self.current is not None and self.last_preference is not None:
            name = region_name(self.store.region_of(self.last_preference))
            recheck = int(self.drift_cfg.recheck)
            if name in self.pre_drift_beta and len(self.current.returns) >= recheck:
                before = self.pre_drift_beta.pop(name)
                if self.current.beta < before:
                    self.store.policies.pop(self.region_of_name[name], None)
                    self.events.append(
                        {
                            "event": "dropped",
                            "region": name,
                            "episode": self.recorder.episode - 1,
                            "beta_before": before,
                            "beta_after": self.current.beta,
                        }
                    )
                    self.current = None
        super()._switch(preference, seed)

    # -- records and resume -----------------------------------------------
    def _drift_state(self) -> dict:
        return {"history": self.history, "events": self.events, "pre_drift_beta": self.pre_drift_beta}

    def save(self, folder: Path) -> None:
        super().save(folder)
        (folder / "drift.json").write_text(json.dumps(self._drift_state()))

    def load(self, folder: Path) -> None:
        super().load(folder)
        state = json.loads((folder / "drift.json").read_text())
        self.history, self.events = state["history"], state["events"]
        self.pre_drift_beta = {k: float(v) for k, v in state["pre_drift_beta"].items()}
        # the detectors are rebuilt by feeding them the same values again (their alarms were acted on already)
        self.monitor = DriftMonitor(self.drift_cfg, tuple(self.region_of_name))
        for h in self.history:
            self.monitor.observe_observations(h["obs"], h["episode"])
            self.monitor.observe_return(h["region"], h["return"], h["episode"], h.get("preference"))

    def write_records(self, folder) -> None:
        detector = getattr(self.drift_cfg.detector, "value", self.drift_cfg.detector)
        alarms = [e for e in self.events if e["event"] == "alarm"]
        out = {
            "detector": str(detector),
            "alarms": alarms,
            "events": self.events,
            "returns": [{k: h[k] for k in ("episode", "region", "preference", "return")} for h in self.history],
        }
        (Path(folder) / "drift.json").write_text(json.dumps(out, indent=1))
