defaults:
  - ols_schema
  - _self_

name: ols
label: OLS
role: paper
target: gim.morl.methods.ols:OLS
ddpg:
  train_freq: ${budget.atomic_train_freq}   # control steps per gradient step
