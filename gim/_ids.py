"""The Gymnasium ids of the gim envs (scenario name -> (id, entry point)); imports nothing."""

ENV_IDS: dict[str, tuple[str, str]] = {
    "arena": ("gim/Arena-v0", "gim.envs.scenarios.static_arena:ArenaEnv"),
    "sar": ("gim/SearchRescue-v0", "gim.envs.scenarios.search_rescue:SearchRescueEnv"),
    "ts": ("gim/TreasureSearch-v0", "gim.envs.scenarios.treasure_search:TreasureSearchEnv"),
    "rg": ("gim/ResourceGathering-v0", "gim.envs.scenarios.resource_gathering:ResourceGatheringEnv"),
}


def vector_env(env_id: str, num_envs: int = 1, asynchronous: bool = False, **kwargs):
    """``gym.make_vec(id, n, vectorization_mode="vector_entry_point")``: MO-Gymnasium's vector env of ``n`` copies.

    Gymnasium's own ``SyncVectorEnv``/``AsyncVectorEnv`` hold one float reward per env, so they cannot carry
    a reward vector (for any multi-objective env); MO-Gymnasium's ``MOSyncVectorEnv``/``MOAsyncVectorEnv`` can.
    """
    import gymnasium as gym

    try:
        from mo_gymnasium.wrappers.vector import MOAsyncVectorEnv, MOSyncVectorEnv
    except ImportError as exc:  # pragma: no cover - mo-gymnasium is a test extra
        raise ImportError("vectorised gim envs need mo-gymnasium: pip install mo-gymnasium") from exc
    fns = [lambda: gym.make(env_id, disable_env_checker=True, **kwargs) for _ in range(num_envs)]
    return (MOAsyncVectorEnv if asynchronous else MOSyncVectorEnv)(fns)


def register_envs() -> None:
    """Register every gim env id with Gymnasium (idempotent)."""
    import functools

    import gymnasium as gym

    for env_id, entry in ENV_IDS.values():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, vector_entry_point=functools.partial(vector_env, env_id))
