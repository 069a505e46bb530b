defaults:
  - tlo_schema
  - _self_

name: tlo
