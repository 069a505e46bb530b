defaults:
  - rg_schema
  - _self_

name: rg
target: gim.envs.scenarios.resource_gathering:ResourceGathering   # the Scenario class (its id, objectives, drawing)
gold: 2
gems: 2
enemies: 2
attack_probability: 0.1
tlo_objective: 0                   # threshold the resources brought home ...
tlo_thresholds: [1.0, 2.0, 4.0]    # ... then fewest attacks
hv_reference: [0.0, -20.0]
