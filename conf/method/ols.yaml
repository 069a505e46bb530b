defaults:
  - ols_schema
  - _self_

name: ols
