# a floor: uniformly random wheel controls at every step (not the paper's)
defaults:
  - method_schema
  - _self_

name: random_actions
label: random actions
role: floor
target: gim.morl.methods.random_actions:RandomActions
