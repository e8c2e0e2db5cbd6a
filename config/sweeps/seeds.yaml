# Three training seeds of each model at the study's 2.0 m/s, on the scripted-bound prior.
# python -m stoch2_policy.sweep config/sweeps/seeds.yaml
out: runs/sweeps/seeds
settings:
  steps: 2000000
  envs: 1          # one rollout worker (one core) per run: two runs at once on two cores
  v_des: 2.0
grid:
  spine: [active, rigid]
  seed: [0, 1, 2]
