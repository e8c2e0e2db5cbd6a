# Twenty-first stop: the spine schedule's 0.75 m/s entry (which runs its 0.5 m/s commands, the
# one cell of the issue's 60 s test that falls) fine-tuned from itself with its own training
# settings except 60 s episodes (episode_steps 6000 instead of 2000), training seeds 0-2.
# The rule: docs/study/ablations/rules.md, "Long episodes for the 0.75 m/s entry, and a
# confirmation of the last screen". Picked with
# python -m stoch2_policy.pick RUN --speeds 0.75 --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/long_episodes_v075.yaml
# (docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt is the spine 0.75 m/s entry until the
# twenty-fourth stop, bit for bit; the released spine_speeds/v0.75.pt has been the domain-randomisation pick since.)
out: runs/sweeps/long_episodes_v075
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
  # spine_speeds/v0.75.pt's own settings (sigma 0.3, value normalisation, Monte Carlo critic
  # warm-up of 20 updates, 5 s checks)
  v_des: 0.75
  spine: active
  sigma: 0.3
  ppo.value_norm: true
  critic_warmup: 20
  critic_warmup_mc: true
  check_seconds: 5.0
  init_from: docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt
points:
  - {name: spine_v0.75_long_seed0, seed: 0}
  - {name: spine_v0.75_long_seed1, seed: 1}
  - {name: spine_v0.75_long_seed2, seed: 2}
