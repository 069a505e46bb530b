# @package _global_
# the paper's numbers: 100 cycles x 2500 episodes x 150 steps per run
budget:
  name: paper
  bench_steps: 5000
  seeds: 15
skill_learning:
  cycles: 100
  episodes_per_cycle: 2500
  eval_episodes: 10
  last_cycles: 10
  ddpg:
    buffer_size: 1000000
protocol:
  relabel_replay: false   # Algorithm 2: an empty replay buffer at every preference block
