defaults:
  - tlo_schema
  - _self_

name: tlo
label: TLO
role: paper
target: gim.morl.methods.tlo:TLO
ddpg:
  train_freq: ${budget.atomic_train_freq}   # control steps per gradient step
