defaults:
  - tlo_schema
  - _self_

name: tlo
ddpg:
  train_freq: ${budget.atomic_train_freq}   # control steps per gradient step
