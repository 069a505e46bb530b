defaults:
  - rg_schema
  - _self_

name: rg
gold: 2
gems: 2
enemies: 2
attack_probability: 0.1
