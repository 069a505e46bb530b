"""PyBullet robot envs: the static arena and three multi-objective scenarios.

Importing this package registers the Gymnasium ids ``gim/Arena-v0``,
``gim/SearchRescue-v0``, ``gim/TreasureSearch-v0`` and
``gim/ResourceGathering-v0``.
"""

from __future__ import annotations

from gim._ids import ENV_IDS, register_envs

register_envs()

__all__ = ["ENV_IDS", "make_env", "register_envs"]


def make_env(cfg, **kwargs):
    """Build the env a composed config asks for (``cfg.scenario``, ``cfg.env``, seed, group).

    The layout seed is ``cfg.seed``; ``stationary=false`` turns on the moves.
    """
    from omegaconf import OmegaConf

    from gim.config import SCENARIO_SCHEMAS
    from gim.envs.scenarios import ArenaEnv, ResourceGatheringEnv, SearchRescueEnv, TreasureSearchEnv

    classes = {
        "arena": ArenaEnv,
        "sar": SearchRescueEnv,
        "ts": TreasureSearchEnv,
        "rg": ResourceGatheringEnv,
    }
    name = cfg.scenario.name
    if name not in SCENARIO_SCHEMAS:
        from gim.errors import UserError

        raise UserError(f"unknown scenario '{name}'; valid choices: {', '.join(sorted(classes))}")
    return classes[name](
        layout_seed=int(cfg.seed),
        non_stationary=not bool(cfg.stationary),
        env_config=OmegaConf.to_object(cfg.env),
        scenario_config=OmegaConf.to_object(cfg.scenario),
        **kwargs,
    )
