# Sixteenth stop, after config/sweeps/spine_slow_vn.yaml: its 0.5 m/s fine-tunes held the speed
# but every pick fell in 10 of 10 runs of 60 s. A smaller step down from the 1.0 m/s entry: the
# same settings at v_des 0.75. A 0.75 m/s entry would serve the schedule's 0.5 m/s commands
# (the nearest entry) 0.25 m/s closer than the 1.0 m/s entry does.
# python -m stoch2_policy.sweep config/sweeps/spine_075_vn.yaml
out: runs/sweeps/spine_075_vn
settings:
  prior: rhythm
  spine: active
  spine_torque_limit_nm: 7.0
  v_des: 0.75
  sigma: 0.3
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 250000
  envs: 1
  eval_every: 10
  critic_warmup: 20
  critic_warmup_mc: true
  ppo.value_norm: true
  init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.pt
grid:
  seed: [0, 1, 2]
