# Issue 10's ablation of the rhythm, one seed each: the learned rhythm (the policy sets the
# bound's frequency and stride on top of a residual) for both models at the study's 2.0 m/s.
# python -m stoch2_policy.sweep config/sweeps/rhythm_and_scratch.yaml
out: runs/sweeps/rhythm_and_scratch
settings:
  v_des: 2.0
  steps: 900000
  envs: 1
grid:
  prior: [rhythm]
  spine: [active, rigid]
  seed: [0]
