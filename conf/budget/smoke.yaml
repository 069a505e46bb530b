# seconds: what the tests use
defaults:
  - budget_schema
  - _self_

name: smoke
bench_steps: 300
