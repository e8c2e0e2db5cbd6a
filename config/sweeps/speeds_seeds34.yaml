# Nineteenth stop: seeds 3 and 4 of the headline at 0.5, 1.0 and 2.5 m/s, 7 N m spine and
# rigid, exactly as seeds 0-2 were (config/sweeps/speeds.yaml, top_speed.yaml): 0.5 and 1.0 m/s
# fine-tune that seed's 1.5 m/s headline policy for 0.15 M steps, 2.5 m/s its 2.0 m/s one for
# 0.3 M. Picked as seeds 0-2 were (the rule in docs/study/ablations/rules.md):
# python -m stoch2_policy.pick RUN --speeds V --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/speeds_seeds34.yaml
out: runs/sweeps/speeds_seeds34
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
  - {name: spine7_v2.5_seed3, v_des: 2.5, steps: 300000, spine: active, seed: 3,
     init_from: docs/study/policies/headline/spine7_v2.0_seed3.pt}
  - {name: rigid_v2.5_seed3, v_des: 2.5, steps: 300000, spine: rigid, seed: 3,
     init_from: docs/study/policies/headline/rigid_v2.0_seed3.pt}
  - {name: spine7_v2.5_seed4, v_des: 2.5, steps: 300000, spine: active, seed: 4,
     init_from: docs/study/policies/headline/spine7_v2.0_seed4.pt}
  - {name: rigid_v2.5_seed4, v_des: 2.5, steps: 300000, spine: rigid, seed: 4,
     init_from: docs/study/policies/headline/rigid_v2.0_seed4.pt}
  - {name: spine7_v1.0_seed3, v_des: 1.0, spine: active, seed: 3,
     init_from: docs/study/policies/headline/spine7_v1.5_seed3.pt}
  - {name: rigid_v1.0_seed3, v_des: 1.0, spine: rigid, seed: 3,
     init_from: docs/study/policies/headline/rigid_v1.5_seed3.pt}
  - {name: spine7_v0.5_seed3, v_des: 0.5, spine: active, seed: 3,
     init_from: docs/study/policies/headline/spine7_v1.5_seed3.pt}
  - {name: rigid_v0.5_seed3, v_des: 0.5, spine: rigid, seed: 3,
     init_from: docs/study/policies/headline/rigid_v1.5_seed3.pt}
  - {name: spine7_v1.0_seed4, v_des: 1.0, spine: active, seed: 4,
     init_from: docs/study/policies/headline/spine7_v1.5_seed4.pt}
  - {name: rigid_v1.0_seed4, v_des: 1.0, spine: rigid, seed: 4,
     init_from: docs/study/policies/headline/rigid_v1.5_seed4.pt}
  - {name: spine7_v0.5_seed4, v_des: 0.5, spine: active, seed: 4,
     init_from: docs/study/policies/headline/spine7_v1.5_seed4.pt}
  - {name: rigid_v0.5_seed4, v_des: 0.5, spine: rigid, seed: 4,
     init_from: docs/study/policies/headline/rigid_v1.5_seed4.pt}
