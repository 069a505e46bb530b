defaults:
  - ts_schema
  - _self_

name: ts
treasure_values: [0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7]
