# Fifteenth stop: the fourteenth stop's steering fine-tune of the rigid 2.0 m/s entry
# (steer_v2.yaml) with the velocity term narrowed, sigma 1.0 -> 0.3: its heading picks held the
# heading but ran 2.17-2.24 m/s at the 2.0 command, which sigma 1.0 hardly penalises
# (exp(-0.2^2 / 2) = 0.98; with sigma 0.3: 0.80). Everything else is steer_v2's.
# python -m stoch2_policy.sweep config/sweeps/steer_v2_sigma.yaml
out: runs/sweeps/steer_v2_sigma
settings:
  prior: rhythm
  sigma: 0.3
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
  - {name: rigid_v2.0_steer_sigma_seed0, v_des: 2.0, seed: 0, w_pitch: 2.0, observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
  - {name: rigid_v2.0_steer_sigma_seed1, v_des: 2.0, seed: 1, w_pitch: 2.0, observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
