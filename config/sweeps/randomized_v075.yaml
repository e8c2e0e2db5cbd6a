# Twenty-fourth stop: the spine schedule's 0.75 m/s entry (which runs its 0.5 m/s commands, the
# one cell of the issue's 60 s test that falls) fine-tuned with domain randomisation
# (EnvConfig.randomize: each episode draws the foot friction from 0.55-0.8 and the leg motors'
# torque limit from 5-8 N m; the spine motors keep 7 N m), as config/sweeps/randomized.yaml did
# for the 2.0 m/s entry. Two parents: the entry with its own settings (20 s episodes), and its
# 60 s-episode fine-tune spine_v0.75_long_seed1 (twenty-first stop) with 60 s episodes.
# The rule: docs/study/ablations/rules.md, "Domain randomisation for the spine's 0.75 m/s
# entry". Picked (at the nominal robot) with
# python -m stoch2_policy.pick RUN --speeds 0.75 --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/randomized_v075.yaml
# (docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt is the spine 0.75 m/s entry until the
# twenty-fourth stop, bit for bit; the released spine_speeds/v0.75.pt has been the domain-randomisation pick since.)
out: runs/sweeps/randomized_v075
settings:
  prior: rhythm
  randomize: true
  lateral_kp_roll: 0.06
  lateral_kd_roll: 0.005
  lateral_kp_yaw: 0.6
  lateral_kd_yaw: 0.05
  ppo.lr: 0.0001
  ppo.init_log_std: -1.5
  steps: 100000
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
points:
  - {name: spine_v0.75_dr_seed0, seed: 0, episode_steps: 2000,
     init_from: docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt}
  - {name: spine_v0.75_dr_seed1, seed: 1, episode_steps: 2000,
     init_from: docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt}
  - {name: spine_v0.75_longdr_seed0, seed: 0, episode_steps: 6000,
     init_from: docs/study/ablations/long_episodes_v075/picks/spine_v0.75_long_seed1.pt}
  - {name: spine_v0.75_longdr_seed1, seed: 1, episode_steps: 6000,
     init_from: docs/study/ablations/long_episodes_v075/picks/spine_v0.75_long_seed1.pt}
