defaults:
  - gim_morl_schema
  - _self_

name: gim_morl
label: GIM-MORL
role: paper
target: gim.morl.methods.gim_morl:GIMMORL
