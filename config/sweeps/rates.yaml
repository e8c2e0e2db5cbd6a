# Issue 10, bounds that last, second attempt: the body's rates as policy inputs. The
# study's 34-D observation has no gyro and the actor no memory, so a policy cannot tell a
# body pitching over from one at the same angle on its way back; the 60 s falls are such
# pitch-overs out of a steady gait. Each of the ten released schedule entries continues
# for 0.3 M steps with the roll, pitch and yaw rates added to its inputs (observe_rates:
# the prior differences the quaternion over one control period; the new inputs enter
# through zero weights, so each run starts from the entry's own behaviour). Every other
# setting is the entry's own (its file's provenance).
# python -m stoch2_policy.sweep config/sweeps/rates.yaml
out: runs/sweeps/rates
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
  observe_rates: true
points:
  - {name: spine7_v0.5, v_des: 0.5, spine: active, seed: 2,
     init_from: docs/study/policies/speeds/spine7_v0.5_seed2.pt}
  - {name: rigid_v0.5, v_des: 0.5, spine: rigid, seed: 1, sigma: 0.3,
     init_from: docs/study/policies/slow_sigma/rigid_v0.5_seed1.pt}
  - {name: spine7_v1.0, v_des: 1.0, spine: active, seed: 0, sigma: 0.3,
     init_from: docs/study/policies/slow_sigma/spine7_v1.0_seed0.pt}
  - {name: rigid_v1.0, v_des: 1.0, spine: rigid, seed: 0,
     init_from: docs/study/policies/speeds/rigid_v1.0_seed0.pt}
  - {name: spine7_v2.0, v_des: 2.0, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  - {name: rigid_v2.0, v_des: 2.0, spine: rigid, seed: 1, w_pitch: 2.0,
     init_from: docs/study/policies/pitch/rigid_v2.0_seed1.pt}
  - {name: spine7_v2.5, v_des: 2.5, spine: active, seed: 0,
     init_from: docs/study/policies/speeds/spine7_v2.5_seed0.pt}
  - {name: rigid_v2.5, v_des: 2.5, spine: rigid, seed: 2,
     init_from: docs/study/policies/speeds/rigid_v2.5_seed2.pt}
  - {name: spine7_v1.5, v_des: 1.5, spine: active, seed: 2,
     init_from: docs/study/policies/headline/spine7_v1.5_seed2.pt}
  - {name: rigid_v1.5, v_des: 1.5, spine: rigid, seed: 2, w_pitch: 2.0,
     init_from: docs/study/policies/pitch/rigid_v1.5_seed2.pt}
