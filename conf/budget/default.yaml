# @package _global_
# the whole pipeline on a 2-core machine in about an hour and a half
budget:
  name: default
  bench_steps: 2000
  seeds: 6       # the fewest with which a paired two-sided Wilcoxon test can reach p < 0.05
  atomic_train_freq: 5   # IM-MORL, OLS, TLO: one gradient step per 5 control steps, as HDDPG's one per skill
skill_learning:
  cycles: 40             # GIME tries every skill once first; 40 uniform draws miss a given skill with p = 1.5 %
  episodes_per_cycle: 4
  eval_episodes: 1       # the success ratio over the last 10 cycles still rests on 10 episodes per skill
  last_cycles: 10
  ddpg:
    buffer_size: 30000
protocol:
  train_episodes: 40
  test_episodes: 5      # a median of 5 episodes per test preference (of 2 it is a mean)
  episodes_per_preference: 8
  eval_episodes: 2
env:
  nonstationary:
    every_episodes: 6    # scaled with the episodes: 10 moves in 60 episodes (paper: 49 in 5000)
