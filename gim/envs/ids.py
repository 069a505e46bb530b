"""The Gymnasium ids of the gim envs, from the scenario registry; imports no env."""

ENTRY_POINT = "gim.envs.robot_env:RobotEnv"
EPISODE_STEPS = 150  # the paper's time-bounded episode: gim.config.SimConfig.episode_steps' default


def env_ids() -> dict[str, str]:
    """Scenario name -> Gymnasium id, for every registered scenario (``conf/scenario/*.yaml``)."""
    from gim.envs.scenarios.registry import env_ids as ids

    return ids()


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
    """Register every registered scenario's env id with Gymnasium (idempotent; call it again after adding a
    scenario to the registry)."""
    import functools

    import gymnasium as gym

    for name, env_id in env_ids().items():
        if env_id and env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=ENTRY_POINT,
                kwargs={"scenario": name},
                vector_entry_point=functools.partial(vector_env, env_id),
                # Gymnasium's TimeLimit at the env's own default length (env.sim.episode_steps), so that the
                # truncation is visible in the spec; an env made longer needs max_episode_steps=N as well
                max_episode_steps=EPISODE_STEPS,
            )
