# Thirteenth stop, after config/sweeps/value_norm.yaml and value_norm_seeds.yaml: the value_norm
# fine-tune (PopArt critic, 20 warm-up updates on lambda = 1 returns) of the entries that still
# fall on the held-out seeds 600-619 (docs/study/fall_rates_stop12/): the spine 1.5 m/s entry
# (3 of 20; 3 of 5 on seeds 0-4), two more training seeds of it; the spine and rigid 2.0 m/s
# entries (1 of 20 each, never fine-tuned this way); the rigid 0.5 m/s entry (1 of 20) and the
# rigid 1.0 m/s entry (2 of 20) one more seed each. Every other setting is the entry's own (its
# provenance), with no pushes; the entries are the ones released before this sweep.
# python -m stoch2_policy.sweep config/sweeps/value_norm_more.yaml
out: runs/sweeps/value_norm_more
settings:
  prior: rhythm
  episode_steps: 2000
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 150000
  envs: 1
  eval_every: 10
  critic_warmup: 20
  critic_warmup_mc: true
  ppo.value_norm: true
points:
  - {name: spine7_v1.5_vn_seed0, v_des: 1.5, spine: active, seed: 0,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.5.pt}
  - {name: spine7_v1.5_vn_seed1, v_des: 1.5, spine: active, seed: 1,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.5.pt}
  - {name: spine7_v2.0_vn, v_des: 2.0, spine: active, seed: 0,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v2.pt}
  - {name: rigid_v2.0_vn, v_des: 2.0, spine: rigid, seed: 0, w_pitch: 2.0, observe_rates: true,
     init_from: docs/study/policies/rigid_speeds_v2_stop15/v2.pt}
  - {name: rigid_v0.5_vn_seed2, v_des: 0.5, spine: rigid, seed: 2, sigma: 0.3,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v0.5.pt}
  - {name: rigid_v1.0_vn_seed3, v_des: 1.0, spine: rigid, seed: 3, observe_rates: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v1.pt}
