# Tried for the headline, and dropped (docs/study/ablations/README.md): one speed-conditioned policy (0.4-2.6 m/s) per model x
# spine actuator x training seed, on the learned rhythm, with the lateral stabiliser
# (src/stoch2_policy/stoch2_policy/lateral.py) and 20 s episodes for bounds that last.
# Each seed fine-tunes its own parent: the fixed-speed (2.0 m/s) rhythm policy of the same
# seed and setting (docs/study/policies/; rhythm_seeds.yaml, rhythm_and_scratch.yaml,
# spine_limit.yaml), so the three seeds of a setting share no training.
# python -m stoch2_policy.sweep config/sweeps/headline.yaml
out: runs/sweeps/speed_conditioned_lateral
settings:
  prior: rhythm
  speed_command: true
  v_des_min: 0.4
  v_des_max: 2.6
  sigma: 0.5
  episode_steps: 2000
  command_hold_steps: 500
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  critic_warmup: 5
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 450000
  envs: 1
points:
  - {name: spine7_seed0, spine: active, seed: 0, init_from: spine_rhythm}
  - {name: rigid_seed0, spine: rigid, seed: 0, init_from: rigid_rhythm}
  - {name: spine7_seed1, spine: active, seed: 1, init_from: docs/study/policies/spine7_rhythm_seed1.pt}
  - {name: rigid_seed1, spine: rigid, seed: 1, init_from: docs/study/policies/rigid_rhythm_seed1.pt}
  - {name: spine7_seed2, spine: active, seed: 2, init_from: docs/study/policies/spine7_rhythm_seed2.pt}
  - {name: rigid_seed2, spine: rigid, seed: 2, init_from: docs/study/policies/rigid_rhythm_seed2.pt}
  - {name: spine16_seed0, spine: active, spine_torque_limit_nm: 16.0, seed: 0,
     init_from: docs/study/policies/spine16_rhythm_seed0.pt}
  - {name: spine16_seed1, spine: active, spine_torque_limit_nm: 16.0, seed: 1,
     init_from: docs/study/policies/spine16_rhythm_seed1.pt}
  - {name: spine16_seed2, spine: active, spine_torque_limit_nm: 16.0, seed: 2,
     init_from: docs/study/policies/spine16_rhythm_seed2.pt}
