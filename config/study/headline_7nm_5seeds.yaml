# Eighteenth stop: the headline at 1.5 and 2.0 m/s with five training seeds per model (7 N m
# spine motors, rigid): seeds 0-2 of config/study/headline_7nm.yaml and seeds 3-4 trained and
# picked exactly as they were (config/sweeps/rhythm_seeds34.yaml, headline_seeds34.yaml; the
# rule in docs/study/ablations/rules.md). The study's 5 x 10 s protocol, through the graph.
# python -m stoch2_analysis.study --file config/study/headline_7nm_5seeds.yaml
title: Spine (7 N m spine motors) versus rigid at 1.5 and 2.0 m/s, five training seeds
out: runs/study_headline_7nm_5seeds
trials: 5
seconds: 10.0
workers: 2
endurance: docs/study/headline_7nm_5seeds/endurance.json
models:
  active:
    1.5: [docs/study/policies/headline/spine7_v1.5_seed0.pt, docs/study/policies/headline/spine7_v1.5_seed1.pt, docs/study/policies/headline/spine7_v1.5_seed2.pt, docs/study/policies/headline/spine7_v1.5_seed3.pt, docs/study/policies/headline/spine7_v1.5_seed4.pt]
    2.0: [docs/study/policies/headline/spine7_v2.0_seed0.pt, docs/study/policies/headline/spine7_v2.0_seed1.pt, docs/study/policies/headline/spine7_v2.0_seed2.pt, docs/study/policies/headline/spine7_v2.0_seed3.pt, docs/study/policies/headline/spine7_v2.0_seed4.pt]
  rigid:
    1.5: [docs/study/policies/headline/rigid_v1.5_seed0.pt, docs/study/policies/headline/rigid_v1.5_seed1.pt, docs/study/policies/headline/rigid_v1.5_seed2.pt, docs/study/policies/headline/rigid_v1.5_seed3.pt, docs/study/policies/headline/rigid_v1.5_seed4.pt]
    2.0: [docs/study/policies/headline/rigid_v2.0_seed0.pt, docs/study/policies/headline/rigid_v2.0_seed1.pt, docs/study/policies/headline/rigid_v2.0_seed2.pt, docs/study/policies/headline/rigid_v2.0_seed3.pt, docs/study/policies/headline/rigid_v2.0_seed4.pt]
