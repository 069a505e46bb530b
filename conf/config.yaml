# The root config: `gim <command> key=value ...` overrides any of these.
# The schema (gim/config.py) rejects unknown keys and values of the wrong type.
defaults:
  - gim_schema
  - scenario: ts
  - budget: smoke
  - _self_

seed: 0            # run k uses seed k for the layout, for every method alike
stationary: true   # false: every 100 episodes 25 % of the objects move
runs_dir: runs
