"""PyBullet robot envs: the static arena and three multi-objective scenarios.

Importing this package registers the Gymnasium ids ``gim/Arena-v0``,
``gim/SearchRescue-v0``, ``gim/TreasureSearch-v0`` and
``gim/ResourceGathering-v0``.
"""

from __future__ import annotations

import gymnasium as gym

#: scenario name (as in ``scenario=...``) -> (Gymnasium id, env class path)
ENV_IDS: dict[str, tuple[str, str]] = {
    "arena": ("gim/Arena-v0", "gim.envs.scenarios.static_arena:ArenaEnv"),
    "sar": ("gim/SearchRescue-v0", "gim.envs.scenarios.search_rescue:SearchRescueEnv"),
    "ts": ("gim/TreasureSearch-v0", "gim.envs.scenarios.treasure_search:TreasureSearchEnv"),
    "rg": ("gim/ResourceGathering-v0", "gim.envs.scenarios.resource_gathering:ResourceGatheringEnv"),
}


def register_envs() -> None:
    """Register every gim env id with Gymnasium (idempotent)."""
    for env_id, entry in ENV_IDS.values():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)


register_envs()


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
