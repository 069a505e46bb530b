# the ceiling (not the paper's, not a learner): a scripted planner that knows the objects' positions; test phase only
defaults:
  - method_schema
  - _self_

name: oracle
label: oracle
role: ceiling
target: gim.morl.methods.oracle:Oracle
