# Issue 10's slow speeds, a second attempt: the 0.5 and 1.0 m/s policies of
# config/sweeps/speeds.yaml ran 0.9-1.4 m/s (the study's reward width sigma = 1 m/s pays
# 0.73 of its best for 1.3 m/s at a 0.5 m/s target). These continue each of them for
# 0.3 M steps with sigma = 0.3 m/s (0.03 for that miss), all else as there.
# python -m stoch2_policy.sweep config/sweeps/slow_sigma.yaml
out: runs/sweeps/slow_sigma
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
  sigma: 0.3
points:
  - {name: spine7_v0.5_seed0, v_des: 0.5, spine: active, seed: 0,
     init_from: docs/study/policies/speeds/spine7_v0.5_seed0.pt}
  - {name: rigid_v0.5_seed0, v_des: 0.5, spine: rigid, seed: 0,
     init_from: docs/study/policies/speeds/rigid_v0.5_seed0.pt}
  - {name: spine7_v1.0_seed0, v_des: 1.0, spine: active, seed: 0,
     init_from: docs/study/policies/speeds/spine7_v1.0_seed0.pt}
  - {name: rigid_v1.0_seed0, v_des: 1.0, spine: rigid, seed: 0,
     init_from: docs/study/policies/speeds/rigid_v1.0_seed0.pt}
  - {name: spine7_v0.5_seed1, v_des: 0.5, spine: active, seed: 1,
     init_from: docs/study/policies/speeds/spine7_v0.5_seed1.pt}
  - {name: rigid_v0.5_seed1, v_des: 0.5, spine: rigid, seed: 1,
     init_from: docs/study/policies/speeds/rigid_v0.5_seed1.pt}
  - {name: spine7_v1.0_seed1, v_des: 1.0, spine: active, seed: 1,
     init_from: docs/study/policies/speeds/spine7_v1.0_seed1.pt}
  - {name: rigid_v1.0_seed1, v_des: 1.0, spine: rigid, seed: 1,
     init_from: docs/study/policies/speeds/rigid_v1.0_seed1.pt}
  - {name: spine7_v0.5_seed2, v_des: 0.5, spine: active, seed: 2,
     init_from: docs/study/policies/speeds/spine7_v0.5_seed2.pt}
  - {name: rigid_v0.5_seed2, v_des: 0.5, spine: rigid, seed: 2,
     init_from: docs/study/policies/speeds/rigid_v0.5_seed2.pt}
  - {name: spine7_v1.0_seed2, v_des: 1.0, spine: active, seed: 2,
     init_from: docs/study/policies/speeds/spine7_v1.0_seed2.pt}
  - {name: rigid_v1.0_seed2, v_des: 1.0, spine: rigid, seed: 2,
     init_from: docs/study/policies/speeds/rigid_v1.0_seed2.pt}
