# Issue 10, bounds that last, fifth attempt: a critic that knows what a fall costs. Every
# fine-tune since the sixth stop warm-started the actor from a released file with a new
# critic (a released file holds no critic) and 5 critic-only updates. Fitting raw returns of
# about 160 (0.8 a step over the 200-step horizon of gamma 0.995) at lr 1e-4 takes hundreds of
# updates: 30 updates into such a run its critic valued the gait's states at 18 against a
# discounted return of 166 (docs/study/ablations/README.md, twelfth stop), so a fall cost the
# actor about a ninth of what it should. These runs fit the critic to normalised returns
# (ppo.value_norm, PopArt) and warm it up for 20 updates on lambda = 1 returns
# (critic_warmup_mc); the controls repeat two of them as every earlier fine-tune ran. Every
# other setting is the entry's own (its provenance), with no pushes.
# python -m stoch2_policy.sweep config/sweeps/value_norm.yaml
out: runs/sweeps/value_norm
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
points:
  - {name: spine7_v1.5_vn, v_des: 1.5, spine: active, seed: 2, critic_warmup: 20,
     critic_warmup_mc: true, ppo.value_norm: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.5.pt}
  - {name: spine7_v1.5_old, v_des: 1.5, spine: active, seed: 2, critic_warmup: 5,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.5.pt}
  - {name: rigid_v0.5_vn, v_des: 0.5, spine: rigid, seed: 1, sigma: 0.3, critic_warmup: 20,
     critic_warmup_mc: true, ppo.value_norm: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v0.5.pt}
  - {name: rigid_v0.5_old, v_des: 0.5, spine: rigid, seed: 1, sigma: 0.3, critic_warmup: 5,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v0.5.pt}
  - {name: spine7_v1.0_vn, v_des: 1.0, spine: active, seed: 0, sigma: 0.3, critic_warmup: 20,
     critic_warmup_mc: true, ppo.value_norm: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/spine_speeds/v1.pt}
  - {name: rigid_v1.0_vn, v_des: 1.0, spine: rigid, seed: 0, observe_rates: true,
     critic_warmup: 20, critic_warmup_mc: true, ppo.value_norm: true,
     init_from: src/stoch2_policy/stoch2_policy/policies/rigid_speeds/v1.pt}
