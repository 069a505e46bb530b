# @package _global_
# the whole pipeline on a 2-core machine in about two hours
budget:
  name: default
  bench_steps: 2000
skills:
  cycles: 20
  episodes_per_cycle: 10
  eval_episodes: 3
  last_cycles: 10
  ddpg:
    buffer_size: 30000
