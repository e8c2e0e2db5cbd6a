# Issue 10's bounds at every target speed: fixed-speed lateral policies at 0.5 and 1.0 m/s
# for the 7 N m spine and the rigid model (3 training seeds each, the study's per-speed
# method), and a top-speed attempt at 2.5 m/s (seed 0 of each model). Settings as in
# headline.yaml; each run fine-tunes the headline policy of its own seed and model at the
# nearest speed (1.5 m/s for the slow ones, 2.0 m/s for 2.5), so seeds share no training.
# python -m stoch2_policy.sweep config/sweeps/speeds.yaml
out: runs/sweeps/speeds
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
  steps: 150000
  envs: 1
points:
  - {name: spine7_v1.0_seed0, v_des: 1.0, spine: active, seed: 0,
     init_from: docs/study/policies/headline/spine7_v1.5_seed0.pt}
  - {name: rigid_v1.0_seed0, v_des: 1.0, spine: rigid, seed: 0,
     init_from: docs/study/policies/headline/rigid_v1.5_seed0.pt}
  - {name: spine7_v0.5_seed0, v_des: 0.5, spine: active, seed: 0,
     init_from: docs/study/policies/headline/spine7_v1.5_seed0.pt}
  - {name: rigid_v0.5_seed0, v_des: 0.5, spine: rigid, seed: 0,
     init_from: docs/study/policies/headline/rigid_v1.5_seed0.pt}
  - {name: spine7_v1.0_seed1, v_des: 1.0, spine: active, seed: 1,
     init_from: docs/study/policies/headline/spine7_v1.5_seed1.pt}
  - {name: rigid_v1.0_seed1, v_des: 1.0, spine: rigid, seed: 1,
     init_from: docs/study/policies/headline/rigid_v1.5_seed1.pt}
  - {name: spine7_v0.5_seed1, v_des: 0.5, spine: active, seed: 1,
     init_from: docs/study/policies/headline/spine7_v1.5_seed1.pt}
  - {name: rigid_v0.5_seed1, v_des: 0.5, spine: rigid, seed: 1,
     init_from: docs/study/policies/headline/rigid_v1.5_seed1.pt}
  - {name: spine7_v1.0_seed2, v_des: 1.0, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v1.5_seed2.pt}
  - {name: rigid_v1.0_seed2, v_des: 1.0, spine: rigid, seed: 2,
     init_from: docs/study/policies/headline/rigid_v1.5_seed2.pt}
  - {name: spine7_v0.5_seed2, v_des: 0.5, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v1.5_seed2.pt}
  - {name: rigid_v0.5_seed2, v_des: 0.5, spine: rigid, seed: 2,
     init_from: docs/study/policies/headline/rigid_v1.5_seed2.pt}
  - {name: spine7_v2.5_seed0, v_des: 2.5, steps: 300000, spine: active, seed: 0,
     init_from: docs/study/policies/headline/spine7_v2.0_seed0.pt}
  - {name: rigid_v2.5_seed0, v_des: 2.5, steps: 300000, spine: rigid, seed: 0,
     init_from: docs/study/policies/headline/rigid_v2.0_seed0.pt}
