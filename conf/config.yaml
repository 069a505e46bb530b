# The root config: `gim <command> key=value ...` overrides any of these.
# The schema (gim/config.py) rejects unknown keys and values of the wrong type.
defaults:
  - gim_schema
  - scenario: ts
  - sampler: gime
  - method: gim_morl
  - budget: smoke
  - _self_

seed: 0            # run k uses seed k for the layout, for every method alike
stationary: true   # false: every 100 episodes 25 % of the objects move
runs_dir: runs
env:
  nonstationary:
    # every protocol.blocks_between_moves training blocks (the paper's 100 episodes = 4 blocks of 25), at any budget
    every_episodes: ${mul:${protocol.blocks_between_moves},${protocol.episodes_per_preference}}
experiment: gim-morl

hydra:
  run:
    dir: ${runs_dir}/hydra/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${runs_dir}/hydra/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
