# Issue 10's spine-actuator setting: the learned rhythm on the active spine with motors that
# carry the body (16 N m, the rigid model's peak holding torque, docs/study/claims.md),
# three training seeds at the study's 2.0 m/s and the budget of rhythm_seeds.yaml (0.45 M),
# to compare with the 7 N m spine and the rigid model of rhythm_seeds.
# python -m stoch2_policy.sweep config/sweeps/spine_limit.yaml
out: runs/sweeps/spine_limit
settings:
  prior: rhythm
  v_des: 2.0
  steps: 450000
  envs: 1
  spine: active
  spine_torque_limit_nm: 16.0
grid:
  seed: [0, 1, 2]
