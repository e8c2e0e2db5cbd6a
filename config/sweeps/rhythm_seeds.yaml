# Two more training seeds of the learned rhythm for both models at 2.0 m/s (seed 0 is
# rhythm_and_scratch.yaml), at the budget the released spine_rhythm was picked at (0.45 M).
# python -m stoch2_policy.sweep config/sweeps/rhythm_seeds.yaml
out: runs/sweeps/rhythm_seeds
settings:
  prior: rhythm
  v_des: 2.0
  steps: 450000
  envs: 1
grid:
  spine: [active, rigid]
  seed: [1, 2]
