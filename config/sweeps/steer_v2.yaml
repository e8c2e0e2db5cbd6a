# Fourteenth stop: a steering output for the rigid schedule's slow entries. The rigid schedule
# turns up to 99 / 53 / 21 degrees in 60 s at 0.5 / 1.0 / 1.5 m/s (docs/study/
# endurance_schedules_stop13/): the heading law alone cannot hold it, and the policy had no
# output that steers. Each run warm-starts from the released entry with one more output,
# lateral.steer_residual (zero weights: it starts as the entry), which adds up to 0.3 to the
# law's steering, and a heading term in the reward (-2 min(e^2, 0.5^2), e the yaw since the
# episode's start). Every other setting is the entry's own (its provenance), with the value_norm
# fine-tune's settings as in config/sweeps/value_norm_more.yaml.
# The same for the 2.0 m/s entry, which ends 60 s runs up to 10.4 degrees off (seeds 0-4).
# python -m stoch2_policy.sweep config/sweeps/steer_v2.yaml
out: runs/sweeps/steer_v2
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
  - {name: rigid_v2.0_steer_seed0, v_des: 2.0, seed: 0, w_pitch: 2.0, observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
  - {name: rigid_v2.0_steer_seed1, v_des: 2.0, seed: 1, w_pitch: 2.0, observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
  - {name: rigid_v2.0_steer_seed2, v_des: 2.0, seed: 2, w_pitch: 2.0, observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
