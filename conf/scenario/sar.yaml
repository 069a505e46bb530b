defaults:
  - sar_schema
  - _self_

name: sar
victims: 4
fires: 4
death_probability: 0.002   # xi, per victim per step (DESIGN.md 4)
