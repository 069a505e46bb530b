# @package _global_
# the budget at which every learner beat both floors on TS stationary (docs/results.md; rules version 2):
# 4x default's training, with default's phase 1 (so default's skill libraries serve it).  README: budgets
budget:
  name: long
  bench_steps: 2000
  seeds: 10      # with 10 non-zero pairs a two-sided Wilcoxon test reaches p = 0.002
skill_learning:
  cycles: 40             # GIME tries every skill once first; 40 uniform draws miss a given skill with p = 1.5 %
  episodes_per_cycle: 4
  eval_episodes: 1       # the success ratio over the last 10 cycles still rests on 10 episodes per skill
  last_cycles: 10
  ddpg:
    buffer_size: 30000
protocol:
  train_episodes: 240    # IM-MORL's share of treasure-reaching episodes on TS rose over 240 episodes (40 were too few)
  test_episodes: 10      # per test preference: the noise study (docs/results.md) asks for at least 10
  episodes_per_preference: 10   # 24 blocks: at least twice the explorer's 11 candidates, every TLO threshold trained
  eval_episodes: 2       # OLS's and TLO's value estimates: the last 2 of each 10-episode training block
