"""The scenarios: what the robot env composes with the arena (a task in panda-gym's sense).

Their registry is ``conf/scenario/*.yaml`` (:mod:`gim.envs.scenarios.registry`); importing this package
imports no scenario and nothing heavy.
"""

from gim.envs.scenarios.registry import env_ids, label, registry, scenario_class, scenarios

__all__ = ["env_ids", "label", "registry", "scenario_class", "scenarios"]
