defaults:
  - ols_schema
  - _self_

name: ols
label: OLS
role: paper
target: gim.morl.methods.ols:OLS
ddpg:
  train_freq: 1   # one gradient step per control step, as every learner (the paper's DDPG)
