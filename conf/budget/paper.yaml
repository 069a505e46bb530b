# the paper's numbers
defaults:
  - budget_schema
  - _self_

name: paper
bench_steps: 5000
