# Seventeenth stop, after config/sweeps/spine_075_vn.yaml (seeds 0-2): its seed-2 pick is the
# spine schedule's 0.75 m/s entry (a 0.5 m/s command runs it) and fell once in 5 runs of 60 s on
# the issue's seeds 0-4 (at 15.2 s, in pitch). Four more seeds of the same fine-tune, the
# settings unchanged, to look for an entry that falls less (docs/study/ablations/rules.md).
# python -m stoch2_policy.sweep config/sweeps/spine_075_vn2.yaml
out: runs/sweeps/spine_075_vn2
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
  seed: [3, 4, 5, 6]
