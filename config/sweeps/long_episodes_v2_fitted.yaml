# Twenty-first stop: the spine schedule's 2.0 m/s entry fine-tuned from itself with 60 s
# episodes AND the fitted critic (value normalisation, 20 Monte Carlo warm-up updates, 5 s
# checks), as the rigid 0.5 m/s fine-tune that replaced its entry was trained; the twentieth
# stop's spine fine-tunes kept the entry's old critic set-up (5 warm-up updates, no
# normalisation). The rule: docs/study/ablations/rules.md, "The spine's 2.0 m/s entry with
# long episodes and the fitted critic". Picked with
# python -m stoch2_policy.pick RUN --speeds 2.0 --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/long_episodes_v2_fitted.yaml
# (docs/study/policies/headline/spine7_v2.0_seed2.pt is the spine 2.0 m/s entry until the twenty-third stop,
# bit for bit; the released spine_speeds/v2.pt has been the domain-randomisation pick since.)
out: runs/sweeps/long_episodes_v2_fitted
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
  v_des: 2.0
  spine: active
  ppo.value_norm: true
  critic_warmup: 20
  critic_warmup_mc: true
  check_seconds: 5.0
  init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt
points:
  - {name: spine_v2.0_fitted_seed0, seed: 0}
  - {name: spine_v2.0_fitted_seed1, seed: 1}
  - {name: spine_v2.0_fitted_seed2, seed: 2}
