# Issue 10's bounds that last, second stage: the 60 s falls of the headline lateral policies
# are pitch-overs (|pitch| > 35 deg after 37-48 s, roll under 10 deg: docs/study/README.md),
# so each headline policy (7 N m spine and rigid, 1.5 and 2.0 m/s, 3 training seeds)
# fine-tunes with a body-pitch penalty, w_pitch * pitch^2 (not the study's reward), from its
# own pick in docs/study/policies/headline/; all else as in headline.yaml.
# python -m stoch2_policy.sweep config/sweeps/pitch.yaml
out: runs/sweeps/pitch
settings:
  prior: rhythm
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  w_pitch: 2.0
  critic_warmup: 5
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 150000
  envs: 1
points:
  - {name: spine7_v2.0_seed0, v_des: 2.0, spine: active, seed: 0,
     init_from: docs/study/policies/headline/spine7_v2.0_seed0.pt}
  - {name: spine7_v1.5_seed0, v_des: 1.5, spine: active, seed: 0,
     init_from: docs/study/policies/headline/spine7_v1.5_seed0.pt}
  - {name: rigid_v2.0_seed0, v_des: 2.0, spine: rigid, seed: 0,
     init_from: docs/study/policies/headline/rigid_v2.0_seed0.pt}
  - {name: rigid_v1.5_seed0, v_des: 1.5, spine: rigid, seed: 0,
     init_from: docs/study/policies/headline/rigid_v1.5_seed0.pt}
  - {name: spine7_v2.0_seed1, v_des: 2.0, spine: active, seed: 1,
     init_from: docs/study/policies/headline/spine7_v2.0_seed1.pt}
  - {name: spine7_v1.5_seed1, v_des: 1.5, spine: active, seed: 1,
     init_from: docs/study/policies/headline/spine7_v1.5_seed1.pt}
  - {name: rigid_v2.0_seed1, v_des: 2.0, spine: rigid, seed: 1,
     init_from: docs/study/policies/headline/rigid_v2.0_seed1.pt}
  - {name: rigid_v1.5_seed1, v_des: 1.5, spine: rigid, seed: 1,
     init_from: docs/study/policies/headline/rigid_v1.5_seed1.pt}
  - {name: spine7_v2.0_seed2, v_des: 2.0, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  - {name: spine7_v1.5_seed2, v_des: 1.5, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v1.5_seed2.pt}
  - {name: rigid_v2.0_seed2, v_des: 2.0, spine: rigid, seed: 2,
     init_from: docs/study/policies/headline/rigid_v2.0_seed2.pt}
  - {name: rigid_v1.5_seed2, v_des: 1.5, spine: rigid, seed: 2,
     init_from: docs/study/policies/headline/rigid_v1.5_seed2.pt}
