# Twenty-second stop: a spine entry at 0.5 m/s trained on 60 s episodes (episode_steps 6000)
# with the fitted critic, the recipe of the rigid schedule's 0.5 m/s entry, from two parents:
# the 0.75 m/s entry and the seventeenth stop's 0.6 m/s seed-2 pick; training seeds 0 and 1.
# The rule: docs/study/ablations/rules.md, "A spine entry at 0.5 m/s trained on 60 s episodes".
# Picked with
# python -m stoch2_policy.pick RUN --speeds 0.5 --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/spine_v05_long.yaml
# (docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt is the spine 0.75 m/s entry until the
# twenty-fourth stop, bit for bit; the released spine_speeds/v0.75.pt has been the domain-randomisation pick since.)
out: runs/sweeps/spine_v05_long
settings:
  prior: rhythm
  spine: active
  spine_torque_limit_nm: 7.0
  v_des: 0.5
  sigma: 0.3
  episode_steps: 6000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 200000
  envs: 1
  eval_every: 10
  critic_warmup: 20
  critic_warmup_mc: true
  ppo.value_norm: true
  check_seconds: 5.0
points:
  - {name: spine_v0.5_from075_seed0, seed: 0, init_from: docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt}
  - {name: spine_v0.5_from075_seed1, seed: 1, init_from: docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt}
  - {name: spine_v0.5_from060_seed0, seed: 0, init_from: docs/study/policies/spine_060/spine7_v0.6_vn_seed2.pt}
  - {name: spine_v0.5_from060_seed1, seed: 1, init_from: docs/study/policies/spine_060/spine7_v0.6_vn_seed2.pt}
