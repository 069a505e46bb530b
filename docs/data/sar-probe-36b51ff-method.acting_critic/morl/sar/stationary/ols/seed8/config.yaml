scenario:
  name: sar
  target: gim.envs.scenarios.search_rescue:SearchRescue
  tlo_objective: 0
  tlo_thresholds:
  - 3.0
  - 6.0
  - 9.0
  - 12.0
  hv_reference:
  - 0.0
  - -40.0
  victims: 4
  fires: 4
  victim_reward: 3.0
  fire_penalty: -5.0
  death_probability: 0.002
  detect_radius: 0.5
  fire_half_size: 0.3
sampler:
  name: gime
  lr: 0.085
  dropout: 0.35
  epochs: 5
  bins: 10
  q_alpha: 0.3
  q_gamma: 0.5
  epsilon: 0.1
  q_init: 0.5
method:
  name: ols
  label: OLS
  role: paper
  target: gim.morl.methods.ols:OLS
  epsilon: 0.001
  acting: critic
  ddpg:
    net_arch:
    - 400
    - 300
    learning_rate: 0.001
    buffer_size: 60000
    learning_starts: 100
    batch_size: 64
    tau: 0.005
    gamma: 0.99
    train_freq: 1
    gradient_steps: 1
    ou_sigma: 0.2
    ou_theta: 0.15
    ou_dt: 1.0
    fused_adam: true
    pre_tanh_penalty: 0.0
protocol:
  train_episodes: 88
  test_episodes: 10
  episodes_per_preference: 4
  eval_episodes: 1
  blocks_between_moves: 4
  relabel_replay: true
  test_learning: true
  preference_step: 0.1
  test_preferences:
  - - 0.66
    - 0.34
  - - 0.33
    - 0.67
  - - 0.28
    - 0.72
  - - 0.54
    - 0.46
  - - 0.68
    - 0.32
  - - 0.44
    - 0.56
  - - 0.88
    - 0.12
  - - 0.65
    - 0.35
  - - 0.48
    - 0.52
  - - 0.71
    - 0.29
budget:
  name: default
  bench_steps: 2000
  seeds: 10
  net_arch:
  - 400
  - 300
env:
  sim:
    control_period: 0.1
    substeps: 4
    episode_steps: 150
  robot:
    f_max: 10.0
    wheel_speed_max: 10.0
  sensors:
    range: 1.0
    height: 0.15
  camera:
    backend: raycast
    format: compact
    size: 64
    fov_deg: 60.0
    height: 0.3
    max_depth: 8.5
  arena:
    size: 6.0
    object_height: 0.5
    object_half_size: 0.15
  nonstationary:
    every_episodes: 16
    fraction: 0.25
skill_learning:
  cycles: 40
  episodes_per_cycle: 4
  eval_episodes: 1
  last_cycles: 10
  tau: 0.3
  ddpg:
    net_arch:
    - 400
    - 300
    learning_rate: 0.001
    buffer_size: 30000
    learning_starts: 300
    batch_size: 64
    tau: 0.005
    gamma: 0.99
    train_freq: 1
    gradient_steps: 1
    ou_sigma: 0.2
    ou_theta: 0.15
    ou_dt: 1.0
    fused_adam: true
    pre_tanh_penalty: 0.01
compute:
  device: auto
  flush_denormal: true
  lean_update: true
lifelong:
  appear_episode: 60
  max_episodes: 400
  method: gim_morl
  drift:
    detector: page_hinkley
    streams: observations
    return_scale: range
    adwin_delta: 0.05
    adwin_clock: 1
    min_window: 5
    grace_period: 10
    ph_delta: 0.005
    ph_threshold: 3.0
    recheck: 3
    features:
    - objects_in_view
skills: /work/main/runs/reproduce-cf0140d/skills/gime/seed8/library
seed: 8
stationary: true
runs_dir: /work/main/runs/sar-probe-36b51ff-method.acting_critic
experiment: gim-morl
