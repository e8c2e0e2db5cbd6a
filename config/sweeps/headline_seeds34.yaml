# Eighteenth stop: headline seeds 3 and 4 at 1.5 and 2.0 m/s, 7 N m spine and rigid, exactly
# as seeds 0-2 (config/sweeps/headline.yaml), each fine-tuning its own parent, that seed's
# 2.0 m/s rhythm policy (config/sweeps/rhythm_seeds34.yaml). Picked as seeds 0-2 were:
# python -m stoch2_policy.pick RUN --speeds V --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/headline_seeds34.yaml
out: runs/sweeps/headline_seeds34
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
  - {name: spine7_v2.0_seed3, v_des: 2.0, spine: active, seed: 3,
     init_from: docs/study/policies/spine7_rhythm_seed3.pt}
  - {name: rigid_v2.0_seed3, v_des: 2.0, spine: rigid, seed: 3,
     init_from: docs/study/policies/rigid_rhythm_seed3.pt}
  - {name: spine7_v2.0_seed4, v_des: 2.0, spine: active, seed: 4,
     init_from: docs/study/policies/spine7_rhythm_seed4.pt}
  - {name: rigid_v2.0_seed4, v_des: 2.0, spine: rigid, seed: 4,
     init_from: docs/study/policies/rigid_rhythm_seed4.pt}
  - {name: spine7_v1.5_seed3, v_des: 1.5, steps: 150000, spine: active, seed: 3,
     init_from: docs/study/policies/spine7_rhythm_seed3.pt}
  - {name: rigid_v1.5_seed3, v_des: 1.5, steps: 150000, spine: rigid, seed: 3,
     init_from: docs/study/policies/rigid_rhythm_seed3.pt}
  - {name: spine7_v1.5_seed4, v_des: 1.5, steps: 150000, spine: active, seed: 4,
     init_from: docs/study/policies/spine7_rhythm_seed4.pt}
  - {name: rigid_v1.5_seed4, v_des: 1.5, steps: 150000, spine: rigid, seed: 4,
     init_from: docs/study/policies/rigid_rhythm_seed4.pt}
