# Twenty-third stop: the spine schedule's 2.0 m/s entry fine-tuned with domain randomisation
# (EnvConfig.randomize: each episode draws the foot friction from 0.55-0.8 and the leg
# motors' torque limit from 5-8 N m; the spine motors keep 7 N m). Two parents: the entry
# itself with its own settings (20 s episodes, 5 critic warm-up updates), and its 60 s-episode
# fine-tune spine_v2.0_long_seed0 with 60 s episodes. The rule: docs/study/ablations/rules.md,
# "Domain randomisation for the spine's 2.0 m/s entry". Picked (at the nominal robot) with
# python -m stoch2_policy.pick RUN --speeds 2.0 --seeds 100 101 --seconds 60 --candidates 8
# python -m stoch2_policy.sweep config/sweeps/randomized.yaml
# (docs/study/policies/headline/spine7_v2.0_seed2.pt is the spine 2.0 m/s entry until the twenty-third stop,
# bit for bit; the released spine_speeds/v2.pt has been the domain-randomisation pick since.)
out: runs/sweeps/randomized
settings:
  prior: rhythm
  randomize: true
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
  critic_warmup: 5
points:
  - {name: spine_v2.0_dr_seed0, seed: 0, episode_steps: 2000,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  - {name: spine_v2.0_dr_seed1, seed: 1, episode_steps: 2000,
     init_from: docs/study/policies/headline/spine7_v2.0_seed2.pt}
  - {name: spine_v2.0_longdr_seed0, seed: 0, episode_steps: 6000,
     init_from: docs/study/ablations/long_episodes/picks/spine_v2.0_long_seed0.pt}
  - {name: spine_v2.0_longdr_seed1, seed: 1, episode_steps: 6000,
     init_from: docs/study/ablations/long_episodes/picks/spine_v2.0_long_seed0.pt}
