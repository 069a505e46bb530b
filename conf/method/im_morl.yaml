defaults:
  - im_morl_schema
  - _self_

name: im_morl
label: IM-MORL
role: paper
target: gim.morl.methods.im_morl:IMMORL
ddpg:
  train_freq: ${budget.atomic_train_freq}   # control steps per gradient step
