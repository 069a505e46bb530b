defaults:
  - im_morl_schema
  - _self_

name: im_morl
ddpg:
  train_freq: ${budget.atomic_train_freq}   # control steps per gradient step
