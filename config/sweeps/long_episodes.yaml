# Twentieth stop: the two schedule entries that fell most in 300 s runs, fine-tuned from
# themselves with their own training settings except 60 s episodes (episode_steps 6000 instead
# of 2000). A screen (docs/study/ablations/rules.md, "Long training episodes"); picked with
# python -m stoch2_policy.pick RUN --speeds V --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/long_episodes.yaml
# (docs/study/policies/headline/spine7_v2.0_seed2.pt is the spine 2.0 m/s entry until the twenty-third stop,
# bit for bit; the released spine_speeds/v2.pt has been the domain-randomisation pick since.)
out: runs/sweeps/long_episodes
settings:
  prior: rhythm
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
points:
  # spine_speeds/v2.pt's own settings (sigma 1.0, critic_warmup 5)
  - {name: spine_v2.0_long_seed0, v_des: 2.0, spine: active, seed: 0, critic_warmup: 5,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  - {name: spine_v2.0_long_seed1, v_des: 2.0, spine: active, seed: 1, critic_warmup: 5,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  # rigid_speeds/v0.5.pt's own settings (sigma 0.3, steering output, heading penalty, value
  # normalisation, Monte Carlo critic warm-up of 20 updates)
  - {name: rigid_v0.5_long_seed0, v_des: 0.5, spine: rigid, seed: 0, sigma: 0.3,
     lateral_steer_residual: 0.3, w_heading: 2.0, heading_cap_rad: 0.5, ppo.value_norm: true,
     critic_warmup: 20, critic_warmup_mc: true, check_seconds: 5.0,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v0.5.pt}
  - {name: rigid_v0.5_long_seed1, v_des: 0.5, spine: rigid, seed: 1, sigma: 0.3,
     lateral_steer_residual: 0.3, w_heading: 2.0, heading_cap_rad: 0.5, ppo.value_norm: true,
     critic_warmup: 20, critic_warmup_mc: true, check_seconds: 5.0,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v0.5.pt}
