# Eighteenth stop: training seeds 3 and 4 of the learned rhythm for both models at 2.0 m/s,
# exactly as seeds 1 and 2 (config/sweeps/rhythm_seeds.yaml), as parents of headline seeds 3
# and 4 (config/sweeps/headline_seeds34.yaml). Picked as seeds 1-2 were:
# python -m stoch2_policy.pick RUN --speeds 2.0 --seeds 100 101 102 103 104 --seconds 10
# python -m stoch2_policy.sweep config/sweeps/rhythm_seeds34.yaml
out: runs/sweeps/rhythm_seeds34
settings:
  prior: rhythm
  v_des: 2.0
  steps: 450000
  envs: 1
grid:
  spine: [active, rigid]
  seed: [3, 4]
