# Fourteenth stop, after config/sweeps/steer.yaml: two more training seeds (3, 4) of its 0.5 and
# 1.0 m/s runs, the same settings. There one run in three (seed 0) learned to use the steering
# output at each speed, and neither seed 0 pick ended more screen runs within 10 degrees than its
# entry (docs/study/ablations/README.md, fourteenth stop).
# python -m stoch2_policy.sweep config/sweeps/steer_seeds34.yaml
out: runs/sweeps/steer_seeds34
settings:
  prior: rhythm
  spine: rigid
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  lateral_steer_residual: 0.3
  w_heading: 2.0
  heading_cap_rad: 0.5
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 250000
  envs: 1
  eval_every: 10
  critic_warmup: 20
  critic_warmup_mc: true
  ppo.value_norm: true
points:
  # (rigid 0.5 m/s: the schedule entry these runs started from, the same bytes as
  #  docs/study/policies/value_norm_more/rigid_v0.5_vn_seed2.pt; replaced in the fourteenth stop)
  # (rigid 1.0 m/s: the schedule entry these runs started from, the same bytes as
  #  docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt; replaced in the fifteenth stop)
  - {name: rigid_v0.5_steer_seed3, v_des: 0.5, seed: 3, sigma: 0.3,
     init_from: docs/study/policies/value_norm_more/rigid_v0.5_vn_seed2.pt}
  - {name: rigid_v0.5_steer_seed4, v_des: 0.5, seed: 4, sigma: 0.3,
     init_from: docs/study/policies/value_norm_more/rigid_v0.5_vn_seed2.pt}
  - {name: rigid_v1.0_steer_seed3, v_des: 1.0, seed: 3, observe_rates: true,
     init_from: docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt}
  - {name: rigid_v1.0_steer_seed4, v_des: 1.0, seed: 4, observe_rates: true,
     init_from: docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt}
