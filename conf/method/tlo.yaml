defaults:
  - tlo_schema
  - _self_

name: tlo
label: TLO
role: paper
target: gim.morl.methods.tlo:TLO
ddpg:
  train_freq: 1   # one gradient step per control step, as every learner (the paper's DDPG)
