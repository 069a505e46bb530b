defaults:
  - gim_morl_drift_schema
  - _self_

# the project's extension (the paper's future work): GIM-MORL with a drift detector; drift.detector=none is GIM-MORL
name: gim_morl_drift
label: drift-aware GIM-MORL
role: extension
target: gim.morl.methods.gim_morl_drift:DriftAwareGIMMORL
ddpg:
  gradient_steps: ${method.skill_steps}   # one gradient step per control step: skill_steps per decision
  learning_starts: 20   # as GIM-MORL's
drift:
  detector: adwin
