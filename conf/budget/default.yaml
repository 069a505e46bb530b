# @package _global_
# every learner beat both floors on TS at it, both groups, in the one-commit run of e11bef7; at d4b6944 (a stronger
# random-skills floor) GIM-MORL and TLO in both groups, OLS in one.  A whole `make reproduce` cost 16.6 core-hours on
# the 2-core AMD EPYC VM of 2026-12-20 (measured, d4b6944) (README: budgets; docs/results.md)
budget:
  name: default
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
  train_episodes: 88     # the test phase (100 episodes, learning online): 53 % of a learner's run on SAR and RG, 38-49 % on TS
  test_episodes: 10      # per test preference: the noise study (docs/results.md) asks for at least 10
  episodes_per_preference: 4   # 22 blocks: twice the explorer's 11 candidates, every TLO threshold trained
  eval_episodes: 1       # OLS's and TLO's value estimates: the last episode of each 4-episode block
