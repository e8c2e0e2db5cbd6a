# Nineteenth stop: the headline at every speed, 0.5-2.5 m/s, with five training seeds per
# model (7 N m spine motors, rigid): seeds 0-2 of config/study/headline_7nm.yaml, seeds 3-4 at
# 1.5 and 2.0 m/s of headline_7nm_5seeds.yaml, and seeds 3-4 at 0.5, 1.0 and 2.5 m/s trained
# and picked as seeds 0-2 were (config/sweeps/speeds_seeds34.yaml; the rule in
# docs/study/ablations/rules.md). The study's 5 x 10 s protocol, through the graph.
# python -m stoch2_analysis.study --file config/study/headline_7nm_5seeds_all.yaml
title: Spine (7 N m spine motors) versus rigid at 0.5-2.5 m/s, five training seeds
out: runs/study_headline_7nm_5seeds_all
trials: 5
seconds: 10.0
workers: 2
endurance: docs/study/headline_7nm_5seeds_all/endurance.json
models:
  active:
    0.5: [docs/study/policies/speeds/spine7_v0.5_seed0.pt, docs/study/policies/speeds/spine7_v0.5_seed1.pt, docs/study/policies/speeds/spine7_v0.5_seed2.pt, docs/study/policies/speeds/spine7_v0.5_seed3.pt, docs/study/policies/speeds/spine7_v0.5_seed4.pt]
    1.0: [docs/study/policies/speeds/spine7_v1.0_seed0.pt, docs/study/policies/speeds/spine7_v1.0_seed1.pt, docs/study/policies/speeds/spine7_v1.0_seed2.pt, docs/study/policies/speeds/spine7_v1.0_seed3.pt, docs/study/policies/speeds/spine7_v1.0_seed4.pt]
    1.5: [docs/study/policies/headline/spine7_v1.5_seed0.pt, docs/study/policies/headline/spine7_v1.5_seed1.pt, docs/study/policies/headline/spine7_v1.5_seed2.pt, docs/study/policies/headline/spine7_v1.5_seed3.pt, docs/study/policies/headline/spine7_v1.5_seed4.pt]
    2.0: [docs/study/policies/headline/spine7_v2.0_seed0.pt, docs/study/policies/headline/spine7_v2.0_seed1.pt, docs/study/policies/headline/spine7_v2.0_seed2.pt, docs/study/policies/headline/spine7_v2.0_seed3.pt, docs/study/policies/headline/spine7_v2.0_seed4.pt]
    2.5: [docs/study/policies/speeds/spine7_v2.5_seed0.pt, docs/study/policies/speeds/spine7_v2.5_seed1.pt, docs/study/policies/speeds/spine7_v2.5_seed2.pt, docs/study/policies/speeds/spine7_v2.5_seed3.pt, docs/study/policies/speeds/spine7_v2.5_seed4.pt]
  rigid:
    0.5: [docs/study/policies/speeds/rigid_v0.5_seed0.pt, docs/study/policies/speeds/rigid_v0.5_seed1.pt, docs/study/policies/speeds/rigid_v0.5_seed2.pt, docs/study/policies/speeds/rigid_v0.5_seed3.pt, docs/study/policies/speeds/rigid_v0.5_seed4.pt]
    1.0: [docs/study/policies/speeds/rigid_v1.0_seed0.pt, docs/study/policies/speeds/rigid_v1.0_seed1.pt, docs/study/policies/speeds/rigid_v1.0_seed2.pt, docs/study/policies/speeds/rigid_v1.0_seed3.pt, docs/study/policies/speeds/rigid_v1.0_seed4.pt]
    1.5: [docs/study/policies/headline/rigid_v1.5_seed0.pt, docs/study/policies/headline/rigid_v1.5_seed1.pt, docs/study/policies/headline/rigid_v1.5_seed2.pt, docs/study/policies/headline/rigid_v1.5_seed3.pt, docs/study/policies/headline/rigid_v1.5_seed4.pt]
    2.0: [docs/study/policies/headline/rigid_v2.0_seed0.pt, docs/study/policies/headline/rigid_v2.0_seed1.pt, docs/study/policies/headline/rigid_v2.0_seed2.pt, docs/study/policies/headline/rigid_v2.0_seed3.pt, docs/study/policies/headline/rigid_v2.0_seed4.pt]
    2.5: [docs/study/policies/speeds/rigid_v2.5_seed0.pt, docs/study/policies/speeds/rigid_v2.5_seed1.pt, docs/study/policies/speeds/rigid_v2.5_seed2.pt, docs/study/policies/speeds/rigid_v2.5_seed3.pt, docs/study/policies/speeds/rigid_v2.5_seed4.pt]
