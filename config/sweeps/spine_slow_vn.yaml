# Sixteenth stop: a spine entry at 0.5 m/s with a fitted critic. The spine schedule runs 0.5 m/s
# commands on its 1.0 m/s entry (at about 1.0 m/s) since the eleventh stop: its old 0.5 m/s
# entry ran 1.24 m/s and fell in 8 of 20, and fine-tunes with a narrow speed term (sigma 0.3)
# held the speed but fell more. Those fine-tunes started a new critic on raw returns; the
# twelfth stop's ppo.value_norm and critic_warmup_mc fixed that for the other entries, never
# tried at the spine's 0.5 m/s. These runs start from the 1.0 m/s entry, every other setting its
# own (its provenance), with the speed target at 0.5 m/s.
# python -m stoch2_policy.sweep config/sweeps/spine_slow_vn.yaml
out: runs/sweeps/spine_slow_vn
settings:
  prior: rhythm
  spine: active
  spine_torque_limit_nm: 7.0
  v_des: 0.5
  sigma: 0.3
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 250000
  envs: 1
  eval_every: 10
  critic_warmup: 20
  critic_warmup_mc: true
  ppo.value_norm: true
  init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.pt
grid:
  seed: [0, 1, 2]
