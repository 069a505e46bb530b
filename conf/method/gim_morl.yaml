defaults:
  - gim_morl_schema
  - _self_

name: gim_morl
label: GIM-MORL
role: paper
target: gim.morl.methods.gim_morl:GIMMORL
ddpg:
  gradient_steps: ${method.skill_steps}   # one gradient step per control step: skill_steps per decision
  learning_starts: 20   # skills of 5 control steps: the first update after 100 control steps, as the others'
