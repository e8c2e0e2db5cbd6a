# Issue 10's top speed with three training seeds: 2.5 m/s for seeds 1 and 2 of each model,
# as config/sweeps/speeds.yaml ran seed 0 (fine-tunes of the headline 2.0 m/s policy of the
# same seed and model, 0.3 M steps, the same settings).
# python -m stoch2_policy.sweep config/sweeps/top_speed.yaml
out: runs/sweeps/top_speed
settings:
  prior: rhythm
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  critic_warmup: 5
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 300000
  envs: 1
points:
  - {name: spine7_v2.5_seed1, v_des: 2.5, spine: active, seed: 1,
     init_from: docs/study/policies/headline/spine7_v2.0_seed1.pt}
  - {name: rigid_v2.5_seed1, v_des: 2.5, spine: rigid, seed: 1,
     init_from: docs/study/policies/headline/rigid_v2.0_seed1.pt}
  - {name: spine7_v2.5_seed2, v_des: 2.5, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  - {name: rigid_v2.5_seed2, v_des: 2.5, spine: rigid, seed: 2,
     init_from: docs/study/policies/headline/rigid_v2.0_seed2.pt}
