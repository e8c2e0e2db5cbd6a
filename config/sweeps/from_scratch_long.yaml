# Issue 10, item 2 at a larger budget: the study's own method (no gait prior, the 34-D
# observation, the 5-D action, 2.0 m/s), the settings of from_scratch.yaml unchanged but
# for the budget: 4 M steps instead of 0.6 M (the study used 10 M). At 0.6 M both models
# were still climbing (training speed 0.8-1.0 m/s) and neither bounded. Checks every 40
# updates (20 480 steps) to keep their cost near 5 % of the run.
# python -m stoch2_policy.sweep config/sweeps/from_scratch_long.yaml
out: runs/sweeps/from_scratch_long
settings:
  prior: none
  v_des: 2.0
  steps: 4000000
  envs: 1
  eval_every: 40
  ppo.init_log_std: -0.5   # as from_scratch.yaml
grid:
  spine: [active, rigid]
  seed: [0]
