# a modern continuous MORL method beside the paper's comparison (not in its claims): MORL-Baselines' CAPQL,
# behind the optional extra (pip install -e '.[peers]'); gim reproduce does not sweep it
defaults:
  - capql_schema
  - _self_

name: capql
label: CAPQL
role: reference
target: gim.morl.methods.capql:CAPQL
