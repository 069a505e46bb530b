"""Benchmarks (``gim bench``): speed measured as ratios within one run, printed as JSON.

One module per subject: :mod:`~gim.bench.env` (the env, start-up), :mod:`~gim.bench.learner` (the update, N
learners batched, the sanity anchor), :mod:`~gim.bench.throughput` (learning steps), :mod:`~gim.bench.price`
(what ``gim reproduce`` costs), over :mod:`~gim.bench.common`.
"""

from __future__ import annotations

from gim.bench.common import _filled, box_env, env_steps_per_second, throwaway_library
from gim.bench.env import bench_env, bench_startup
from gim.bench.learner import bench_acting, bench_batched, bench_sanity, bench_update, gemm_floor_ms, update_gemms
from gim.bench.price import bench_price, oracle_step_seconds, run_seconds, step_costs
from gim.bench.throughput import SB3_DEFAULTS, bench_capql, bench_learning_step, bench_morl, bench_skills

__all__ = [
    "ALL",
    "BENCHMARKS",
    "SB3_DEFAULTS",
    "_filled",
    "bench_acting",
    "bench_batched",
    "bench_capql",
    "bench_env",
    "bench_learning_step",
    "bench_morl",
    "bench_price",
    "bench_sanity",
    "bench_skills",
    "bench_startup",
    "bench_update",
    "box_env",
    "env_steps_per_second",
    "gemm_floor_ms",
    "oracle_step_seconds",
    "run_benchmarks",
    "run_seconds",
    "step_costs",
    "throwaway_library",
    "update_gemms",
]

#: ``gim bench NAME``: each benchmark's function, its JSON key and the overrides it starts from
BENCHMARKS: dict[str, tuple] = {
    "env": (bench_env, "env", ["budget=default"]),
    "update": (bench_update, "update", ["budget=default"]),
    "batched": (bench_batched, "batched", []),
    "step": (bench_learning_step, "learning_step", ["budget=default"]),
    "skills": (bench_skills, "skills", []),
    "startup": (bench_startup, "startup", []),
    "morl": (bench_morl, "morl", []),  # with a throwaway library on a fresh clone
    "price": (bench_price, "price", []),
    "sanity": (bench_sanity, "sanity", []),
    "capql": (bench_capql, "capql", ["budget=default"]),  # the optional extra (MORL-Baselines)
    "acting": (bench_acting, "acting", ["budget=default"]),  # acting by the critic against by the actor
}


#: what a bare ``gim bench`` (``make bench``) runs, in this order: all but the minutes-long sanity anchor and
#: CAPQL's (the optional extra)
ALL = ("env", "update", "batched", "step", "acting", "skills", "startup", "morl", "price")


def run_benchmarks(name: str | None, overrides: list[str]) -> dict:
    """``{key: result}`` of one benchmark, or of every one in :data:`ALL` when ``name`` is None."""
    from gim.errors import UserError

    if name is not None and name not in BENCHMARKS:
        raise UserError(f"no benchmark {name!r}; choose one of {', '.join(BENCHMARKS)}")
    from gim.schema import BudgetConfig

    # every benchmark measures the original DDPG's 400-300 networks, whatever the budget (smoke's are 64-64)
    paper_net = "budget.net_arch=[" + ",".join(str(w) for w in BudgetConfig().net_arch) + "]"
    out = {}
    for n in ALL if name is None else (name,):
        run, key, base = BENCHMARKS[n]
        out[key] = run([paper_net, *base, *overrides])
    return out
