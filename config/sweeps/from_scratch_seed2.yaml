# Issue 10, items 2 and 4: training seed 2 of the study's own method, so that the
# from-scratch comparison rests on three seeds per model (seeds 0 and 1:
# from_scratch_long.yaml, from_scratch_seed1.yaml). Same budget as seed 1, 1.7 M steps
# (seed 0's picks came from 1.58 and 1.64 M of its 4 M); every other setting as there.
# Two such runs side by side are what this session's 2 cores fit in about an hour.
# python -m stoch2_policy.sweep config/sweeps/from_scratch_seed2.yaml
out: runs/sweeps/from_scratch_seed2
settings:
  prior: none
  v_des: 2.0
  steps: 1700000
  envs: 1
  eval_every: 40
  ppo.init_log_std: -0.5
grid:
  spine: [active, rigid]
  seed: [2]
