# Issue 10's headline policies: one fixed-speed policy per model x spine actuator x training
# seed x target speed (the study's per-speed method; 2.0 m/s for every setting, 1.5 m/s for
# the 7 N m spine and the rigid model, where the study's stride claim lies), on the learned
# rhythm, with the lateral stabiliser (src/stoch2_policy/stoch2_policy/lateral.py) and 20 s
# episodes for bounds that last. Each seed fine-tunes its own parent, the 2.0 m/s rhythm
# policy of the same seed and setting (docs/study/policies/; rhythm_and_scratch.yaml,
# rhythm_seeds.yaml, spine_limit.yaml), so the seeds of a setting share no training.
# python -m stoch2_policy.sweep config/sweeps/headline.yaml
out: runs/sweeps/headline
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
  - {name: spine7_v2.0_seed0, v_des: 2.0, spine: active, seed: 0,
     init_from: spine_rhythm}
  - {name: rigid_v2.0_seed0, v_des: 2.0, spine: rigid, seed: 0,
     init_from: rigid_rhythm}
  - {name: spine16_v2.0_seed0, v_des: 2.0, spine: active, spine_torque_limit_nm: 16.0, seed: 0,
     init_from: docs/study/policies/spine16_rhythm_seed0.pt}
  - {name: spine7_v2.0_seed1, v_des: 2.0, spine: active, seed: 1,
     init_from: docs/study/policies/spine7_rhythm_seed1.pt}
  - {name: rigid_v2.0_seed1, v_des: 2.0, spine: rigid, seed: 1,
     init_from: docs/study/policies/rigid_rhythm_seed1.pt}
  - {name: spine16_v2.0_seed1, v_des: 2.0, spine: active, spine_torque_limit_nm: 16.0, seed: 1,
     init_from: docs/study/policies/spine16_rhythm_seed1.pt}
  - {name: spine7_v2.0_seed2, v_des: 2.0, spine: active, seed: 2,
     init_from: docs/study/policies/spine7_rhythm_seed2.pt}
  - {name: rigid_v2.0_seed2, v_des: 2.0, spine: rigid, seed: 2,
     init_from: docs/study/policies/rigid_rhythm_seed2.pt}
  - {name: spine16_v2.0_seed2, v_des: 2.0, spine: active, spine_torque_limit_nm: 16.0, seed: 2,
     init_from: docs/study/policies/spine16_rhythm_seed2.pt}
  - {name: spine7_v1.5_seed0, v_des: 1.5, steps: 150000, spine: active, seed: 0,
     init_from: spine_rhythm}
  - {name: rigid_v1.5_seed0, v_des: 1.5, steps: 150000, spine: rigid, seed: 0,
     init_from: rigid_rhythm}
  - {name: spine7_v1.5_seed1, v_des: 1.5, steps: 150000, spine: active, seed: 1,
     init_from: docs/study/policies/spine7_rhythm_seed1.pt}
  - {name: rigid_v1.5_seed1, v_des: 1.5, steps: 150000, spine: rigid, seed: 1,
     init_from: docs/study/policies/rigid_rhythm_seed1.pt}
  - {name: spine7_v1.5_seed2, v_des: 1.5, steps: 150000, spine: active, seed: 2,
     init_from: docs/study/policies/spine7_rhythm_seed2.pt}
  - {name: rigid_v1.5_seed2, v_des: 1.5, steps: 150000, spine: rigid, seed: 2,
     init_from: docs/study/policies/rigid_rhythm_seed2.pt}
