# @package _global_
# seconds: what the tests use
budget:
  name: smoke
  bench_steps: 300
skills:
  cycles: 3
  episodes_per_cycle: 1
  eval_episodes: 1
  last_cycles: 2
  ddpg:
    buffer_size: 2000
    learning_starts: 100
