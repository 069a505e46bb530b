defaults:
  - ols_schema
  - _self_

name: ols
ddpg:
  train_freq: ${budget.atomic_train_freq}   # control steps per gradient step
