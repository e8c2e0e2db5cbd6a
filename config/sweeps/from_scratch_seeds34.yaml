# Issue 10, items 2 and 4: training seeds 3 and 4 of the study's own method, so that the
# from-scratch comparison rests on five seeds per model (seeds 0-2: from_scratch_long.yaml,
# from_scratch_seed1.yaml, from_scratch_seed2.yaml). Seed 1's and 2's budget, 1.7 M steps,
# and every other setting as there. The grid lists the seed first, so seed 3's two runs
# start first (two at a time on 2 cores, about an hour a pair on this machine); a sweep
# stopped half-way resumes from its checkpoints.
# python -m stoch2_policy.sweep config/sweeps/from_scratch_seeds34.yaml
out: runs/sweeps/from_scratch_seeds34
settings:
  prior: none
  v_des: 2.0
  steps: 1700000
  envs: 1
  eval_every: 40
  ppo.init_log_std: -0.5
grid:
  seed: [3, 4]
  spine: [active, rigid]
