# A standing start (tenth stop). Every released schedule entry was trained from the study's
# start, the gait beginning with the body dropped from 0.27 m, and none was ever shown a robot
# on its feet. Started standing (endurance --stand 0.5: the stance pose for 0.5 s, then the
# policy), the schedules fall within half a second in nearly every run (docs/study/
# standing_start/). A robot is put down on its feet, so these four entries, the study's
# speeds 1.5 and 2.0 m/s of each model, continue for 0.1 M steps from their released files
# with half of the episodes starting standing (0.3-1.0 s of the stance pose first, drawn per
# episode). Every other setting is the entry's own (its provenance; no pushes). The periodic
# checks and the pick run the same mix of starts.
# python -m stoch2_policy.sweep config/sweeps/stand.yaml
out: runs/sweeps/stand
settings:
  prior: rhythm
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 100000
  envs: 1
  eval_every: 10
  stand_start_prob: 0.5
  stand_start_min_s: 0.3
  stand_start_max_s: 1.0
points:
  # (rigid 1.5 m/s: the schedule entry these runs started from, the same bytes as
  #  docs/study/policies/pitch/rigid_v1.5_seed2.pt; the entry changed in the fourteenth stop)
  - {name: spine7_v1.5, v_des: 1.5, spine: active, seed: 2, critic_warmup: 5,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.5.pt}
  - {name: rigid_v1.5, v_des: 1.5, spine: rigid, seed: 2, critic_warmup: 5, w_pitch: 2.0,
     init_from: docs/study/policies/pitch/rigid_v1.5_seed2.pt}
  - {name: spine7_v2.0, v_des: 2.0, spine: active, seed: 2, critic_warmup: 5,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v2.pt}
  - {name: rigid_v2.0, v_des: 2.0, spine: rigid, seed: 1, critic_warmup: 5, w_pitch: 2.0,
     observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
