defaults:
  - im_morl_schema
  - _self_

name: im_morl
label: IM-MORL
role: paper
target: gim.morl.methods.im_morl:IMMORL
ddpg:
  train_freq: 1   # one gradient step per control step, as every learner (the paper's DDPG)
