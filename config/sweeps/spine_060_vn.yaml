# Seventeenth stop: a step further down from the spine schedule's 0.75 m/s entry, which a 0.5
# m/s command runs at about 0.78 m/s. The same fine-tune (config/sweeps/spine_075_vn.yaml) at
# v_des 0.6, started from that entry, seeds 0-3 (docs/study/ablations/rules.md).
# python -m stoch2_policy.sweep config/sweeps/spine_060_vn.yaml
# (docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt is the spine 0.75 m/s entry until the
# twenty-fourth stop, bit for bit; the released spine_speeds/v0.75.pt has been the domain-randomisation pick since.)
out: runs/sweeps/spine_060_vn
settings:
  prior: rhythm
  spine: active
  spine_torque_limit_nm: 7.0
  v_des: 0.6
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
  init_from: docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt
grid:
  seed: [0, 1, 2, 3]
