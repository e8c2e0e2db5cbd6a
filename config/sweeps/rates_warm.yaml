# Issue 10, bounds that last: config/sweeps/rates.yaml with a critic that has learned the
# entry's values before the actor moves. In the runs of rates.yaml (and margin.yaml) the
# value loss was still 100-180 after the 5 critic-only updates (returns of about 150), and
# the policies got worse as soon as the actor trained: the episodes of the rigid 2.0 m/s
# run shortened from 1300 to 300 steps. Here the critic trains alone for 50 updates
# (25 600 steps), all else as in rates.yaml, for the seven entries that fell in 60 s.
# python -m stoch2_policy.sweep config/sweeps/rates_warm.yaml
out: runs/sweeps/rates_warm
settings:
  prior: rhythm
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  critic_warmup: 50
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
  - {name: spine7_v2.5, v_des: 2.5, spine: active, seed: 0,
     init_from: docs/study/policies/speeds/spine7_v2.5_seed0.pt}
  - {name: rigid_v2.5, v_des: 2.5, spine: rigid, seed: 2,
     init_from: docs/study/policies/speeds/rigid_v2.5_seed2.pt}
