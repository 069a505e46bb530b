defaults:
  - ts_schema
  - _self_

name: ts
target: gim.envs.scenarios.treasure_search:TreasureSearch   # the Scenario class (its id, objectives, drawing)
treasure_values: [0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7]
tlo_objective: 1                   # threshold the treasure's value ...
tlo_thresholds: [0.7, 8.2, 14.0, 19.6, 23.7]  # ... then fastest
hv_reference: [-151.0, 0.0]
