defaults:
  - random_schema
  - _self_

name: random
