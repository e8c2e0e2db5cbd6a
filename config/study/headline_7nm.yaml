# The headline comparison with the study's 7 N m spine motors: three training seeds per model
# and target speed (config/sweeps/headline.yaml for 1.5 and 2.0 m/s, config/sweeps/speeds.yaml
# for 0.5 and 1.0 m/s and seed 0 at 2.5 m/s, config/sweeps/top_speed.yaml for seeds 1-2 at
# 2.5 m/s; the released speed schedules hold one seed of each), the study's
# 5 x 10 s protocol, through the node graph, bags kept under out/.
# python -m stoch2_analysis.study --file config/study/headline_7nm.yaml
title: Spine (7 N m spine motors) versus rigid, learned rhythm with the lateral stabiliser
out: runs/study_headline_7nm
trials: 5
seconds: 10.0
workers: 2
endurance: docs/study/endurance_headline/endurance.json
models:
  active:
    0.5: [docs/study/policies/speeds/spine7_v0.5_seed0.pt, docs/study/policies/speeds/spine7_v0.5_seed1.pt, docs/study/policies/speeds/spine7_v0.5_seed2.pt]
    1.0: [docs/study/policies/speeds/spine7_v1.0_seed0.pt, docs/study/policies/speeds/spine7_v1.0_seed1.pt, docs/study/policies/speeds/spine7_v1.0_seed2.pt]
    1.5: [docs/study/policies/headline/spine7_v1.5_seed0.pt, docs/study/policies/headline/spine7_v1.5_seed1.pt, docs/study/policies/headline/spine7_v1.5_seed2.pt]
    2.0: [docs/study/policies/headline/spine7_v2.0_seed0.pt, docs/study/policies/headline/spine7_v2.0_seed1.pt, docs/study/policies/headline/spine7_v2.0_seed2.pt]
    2.5: [docs/study/policies/speeds/spine7_v2.5_seed0.pt, docs/study/policies/speeds/spine7_v2.5_seed1.pt, docs/study/policies/speeds/spine7_v2.5_seed2.pt]
  rigid:
    0.5: [docs/study/policies/speeds/rigid_v0.5_seed0.pt, docs/study/policies/speeds/rigid_v0.5_seed1.pt, docs/study/policies/speeds/rigid_v0.5_seed2.pt]
    1.0: [docs/study/policies/speeds/rigid_v1.0_seed0.pt, docs/study/policies/speeds/rigid_v1.0_seed1.pt, docs/study/policies/speeds/rigid_v1.0_seed2.pt]
    1.5: [docs/study/policies/headline/rigid_v1.5_seed0.pt, docs/study/policies/headline/rigid_v1.5_seed1.pt, docs/study/policies/headline/rigid_v1.5_seed2.pt]
    2.0: [docs/study/policies/headline/rigid_v2.0_seed0.pt, docs/study/policies/headline/rigid_v2.0_seed1.pt, docs/study/policies/headline/rigid_v2.0_seed2.pt]
    2.5: [docs/study/policies/speeds/rigid_v2.5_seed0.pt, docs/study/policies/speeds/rigid_v2.5_seed1.pt, docs/study/policies/speeds/rigid_v2.5_seed2.pt]
