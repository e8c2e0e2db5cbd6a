# Fourteenth stop: a steering output for the rigid schedule's slow entries. The rigid schedule
# turns up to 99 / 53 / 21 degrees in 60 s at 0.5 / 1.0 / 1.5 m/s (docs/study/
# endurance_schedules_stop13/): the heading law alone cannot hold it, and the policy had no
# output that steers. Each run warm-starts from the released entry with one more output,
# lateral.steer_residual (zero weights: it starts as the entry), which adds up to 0.3 to the
# law's steering, and a heading term in the reward (-2 min(e^2, 0.5^2), e the yaw since the
# episode's start). Every other setting is the entry's own (its provenance), with the value_norm
# fine-tune's settings as in config/sweeps/value_norm_more.yaml.
# python -m stoch2_policy.sweep config/sweeps/steer.yaml
out: runs/sweeps/steer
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
  # (rigid 1.5 m/s: the schedule entry these runs started from, the same bytes as
  #  docs/study/policies/pitch/rigid_v1.5_seed2.pt; the entry changed in the fourteenth stop)
  # (rigid 1.0 m/s: the schedule entry these runs started from, the same bytes as
  #  docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt; replaced in the fifteenth stop)
  - {name: rigid_v0.5_steer_seed0, v_des: 0.5, seed: 0, sigma: 0.3,
     init_from: docs/study/policies/value_norm_more/rigid_v0.5_vn_seed2.pt}
  - {name: rigid_v0.5_steer_seed1, v_des: 0.5, seed: 1, sigma: 0.3,
     init_from: docs/study/policies/value_norm_more/rigid_v0.5_vn_seed2.pt}
  - {name: rigid_v0.5_steer_seed2, v_des: 0.5, seed: 2, sigma: 0.3,
     init_from: docs/study/policies/value_norm_more/rigid_v0.5_vn_seed2.pt}
  - {name: rigid_v1.0_steer_seed0, v_des: 1.0, seed: 0, observe_rates: true,
     init_from: docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt}
  - {name: rigid_v1.0_steer_seed1, v_des: 1.0, seed: 1, observe_rates: true,
     init_from: docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt}
  - {name: rigid_v1.0_steer_seed2, v_des: 1.0, seed: 2, observe_rates: true,
     init_from: docs/study/policies/value_norm_more/rigid_v1.0_vn_seed3.pt}
  - {name: rigid_v1.5_steer_seed0, v_des: 1.5, seed: 0, w_pitch: 2.0,
     init_from: docs/study/policies/pitch/rigid_v1.5_seed2.pt}
  - {name: rigid_v1.5_steer_seed1, v_des: 1.5, seed: 1, w_pitch: 2.0,
     init_from: docs/study/policies/pitch/rigid_v1.5_seed2.pt}
  - {name: rigid_v1.5_steer_seed2, v_des: 1.5, seed: 2, w_pitch: 2.0,
     init_from: docs/study/policies/pitch/rigid_v1.5_seed2.pt}
