# The study's own method: no gait prior, the 34-D observation, the 5-D action, 2.0 m/s.
# python -m stoch2_policy.sweep config/sweeps/from_scratch.yaml
out: runs/sweeps/from_scratch
settings:
  prior: none
  v_des: 2.0
  steps: 600000
  envs: 1
  ppo.init_log_std: -0.5   # no prior to explore around: wider noise than the residual's -1.0
grid:
  spine: [active, rigid]
  seed: [0]
