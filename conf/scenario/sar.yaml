defaults:
  - sar_schema
  - _self_

name: sar
target: gim.envs.scenarios.search_rescue:SearchRescue   # the Scenario class (its id, objectives, drawing)
victims: 4
fires: 4
death_probability: 0.002   # xi, per victim per step (DESIGN.md 4)
tlo_objective: 0                   # threshold the victims found ...
tlo_thresholds: [3.0, 6.0, 9.0, 12.0]  # ... then least fire exposure
hv_reference: [0.0, -40.0]
