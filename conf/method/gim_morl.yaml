defaults:
  - gim_morl_schema
  - _self_

name: gim_morl
