"""PyBullet robot envs: one env class composed with a scenario (the static arena and three multi-objective ones).

Importing this package registers the Gymnasium id of every registered scenario
(``gim-skills/Arena-v0``, ``gim/SearchRescue-v0``, ``gim/TreasureSearch-v0``,
``gim/ResourceGathering-v0``, and any of your own: ``gim.envs.scenarios.registry``).
"""

from __future__ import annotations

from gim.envs.ids import env_ids, register_envs

register_envs()

__all__ = ["env_ids", "make_env", "register_envs"]


def make_env(cfg, **kwargs):
    """Build the env a composed config asks for (``cfg.scenario``, ``cfg.env``, seed, group).

    The layout seed is ``cfg.seed``; ``stationary=false`` turns on the moves.
    """
    from omegaconf import OmegaConf

    from gim.envs.robot_env import RobotEnv
    from gim.envs.scenarios.registry import scenario_class

    return RobotEnv(
        scenario_class(cfg.scenario.name),
        layout_seed=int(cfg.seed),
        non_stationary=not bool(cfg.stationary),
        env_config=OmegaConf.to_object(cfg.env),
        scenario_config=OmegaConf.to_object(cfg.scenario),
        **kwargs,
    )
