# Issue 10, item 2: a second training seed of the study's own method. from_scratch_long.yaml
# (seed 0, 4 M steps) plateaued at about 1 m/s after 1.5 M steps and its picks came from
# 1.58 and 1.64 M; this runs seed 1 of each model to 1.7 M steps (what fitted the session),
# every other setting as there.
# python -m stoch2_policy.sweep config/sweeps/from_scratch_seed1.yaml
out: runs/sweeps/from_scratch_seed1
settings:
  prior: none
  v_des: 2.0
  steps: 1700000
  envs: 1
  eval_every: 40
  ppo.init_log_std: -0.5
grid:
  spine: [active, rigid]
  seed: [1]
