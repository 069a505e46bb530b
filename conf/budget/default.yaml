# @package _global_
# the whole pipeline on a 2-core machine in about two hours
budget:
  name: default
  bench_steps: 2000
  seeds: 6       # the fewest with which a paired two-sided Wilcoxon test can reach p < 0.05
skill_learning:
  cycles: 20
  episodes_per_cycle: 10
  eval_episodes: 2
  last_cycles: 10
  ddpg:
    buffer_size: 30000
protocol:
  train_episodes: 90
  test_episodes: 3
  episodes_per_preference: 15   # long enough blocks for the (fresh) replay buffer to teach something
  eval_episodes: 2
env:
  nonstationary:
    every_episodes: 10   # scaled with the episodes: 11 moves in 120 episodes (paper: 49 in 5000)
