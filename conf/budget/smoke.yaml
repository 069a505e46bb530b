# @package _global_
# seconds: what the tests use
budget:
  name: smoke
  bench_steps: 300
  seeds: 2
  net_arch: [64, 64]   # every DDPG's hidden layers (every other budget: the original DDPG's 400-300)
skill_learning:
  cycles: 3
  episodes_per_cycle: 1
  eval_episodes: 1
  last_cycles: 2
  ddpg:
    buffer_size: 2000
    learning_starts: 100
protocol:
  train_episodes: 6
  test_episodes: 1
  episodes_per_preference: 1
  eval_episodes: 0       # a block of 1 episode: OLS's and TLO's value is that episode's return
  preference_step: 0.5   # 3 candidate preferences: 6 training blocks let the explorer choose
