# the whole pipeline on a 2-core machine in about two hours
defaults:
  - budget_schema
  - _self_

name: default
bench_steps: 2000
