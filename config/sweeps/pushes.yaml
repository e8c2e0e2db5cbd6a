# Issue 10, bounds that last, fourth attempt: pushes on the body during training. The 60 s
# falls are rare events of a steady gait that a tiny perturbation reshuffles (ablations
# README, sixth stop); a policy that learns to recover from shoves may stay further from
# them. Four schedule entries that fell most at 0.5-2.0 m/s in the 20-seed fall rates
# (spine 0.5, 1.5, 2.0; rigid 0.5) continue for 0.2 M steps from their released files with
# a horizontal velocity change of 0.3 m/s in a random heading every 1.5-4.5 s (SimConfig
# pushes; at 1.5 m/s these pushes fell the spine entry in 3 of 4 runs of 20 s, the rigid one
# in 0 of 4). Every other setting is the entry's own (its provenance). The periodic checks
# run with the pushes; the pick and every evaluation after it run without, unless named.
# python -m stoch2_policy.sweep config/sweeps/pushes.yaml
out: runs/sweeps/pushes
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
  steps: 200000
  envs: 1
  push_interval_s: 3.0
  push_speed_mps: 0.3
points:
  - {name: spine7_v1.5, v_des: 1.5, spine: active, seed: 2,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.5.pt}
  - {name: rigid_v0.5, v_des: 0.5, spine: rigid, seed: 1, sigma: 0.3,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v0.5.pt}
  # the spine schedule's 0.5 m/s entry when this sweep ran (the eleventh stop took it out of
  # the schedule; the same file, bit for bit, is its source in docs/study/policies/speeds/)
  - {name: spine7_v0.5, v_des: 0.5, spine: active, seed: 2,
     init_from: docs/study/policies/speeds/spine7_v0.5_seed2.pt}
  - {name: spine7_v2.0, v_des: 2.0, spine: active, seed: 2,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v2.pt}
