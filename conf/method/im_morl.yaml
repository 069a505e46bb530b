defaults:
  - im_morl_schema
  - _self_

name: im_morl
