# Twelfth stop, after config/sweeps/value_norm.yaml: two more training seeds of the value_norm
# fine-tune of the spine schedule's 1.0 m/s entry (it serves the 0.5 and 1.0 m/s commands and
# fell in 5 of 20 runs of 60 s on seeds 1400-1419) and of the rigid 1.0 m/s entry (3 of 20;
# its seed-0 run degraded). Settings as in value_norm.yaml; the entries are the ones released
# before this sweep.
# python -m stoch2_policy.sweep config/sweeps/value_norm_seeds.yaml
out: runs/sweeps/value_norm_seeds
settings:
  prior: rhythm
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 150000
  envs: 1
  eval_every: 10
  critic_warmup: 20
  critic_warmup_mc: true
  ppo.value_norm: true
points:
  - {name: spine7_v1.0_vn_seed1, v_des: 1.0, spine: active, seed: 1, sigma: 0.3,
     init_from: docs/study/policies/slow_sigma/spine7_v1.0_seed0.pt}
  - {name: spine7_v1.0_vn_seed2, v_des: 1.0, spine: active, seed: 2, sigma: 0.3,
     init_from: docs/study/policies/slow_sigma/spine7_v1.0_seed0.pt}
  - {name: rigid_v1.0_vn_seed1, v_des: 1.0, spine: rigid, seed: 1, observe_rates: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v1.pt}
  - {name: rigid_v1.0_vn_seed2, v_des: 1.0, spine: rigid, seed: 2, observe_rates: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v1.pt}
