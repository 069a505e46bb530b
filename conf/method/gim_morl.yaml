defaults:
  - gim_morl_schema
  - _self_

name: gim_morl
ddpg:
  ou_sigma: 0.5   # OU noise on the skill value: the ten skills split [-1, 1] into intervals of 0.2, so 0.2 rarely left one
