# The headline comparison with spine motors that carry the body (16 N m: the rigid model's
# peak holding torque), at the study's 2.0 m/s: three training seeds per model
# (config/sweeps/headline.yaml), 5 x 10 s each, through the node graph, bags kept.
# python -m stoch2_analysis.study --file config/study/headline_16nm.yaml
title: Spine (16 N m spine motors) versus rigid, learned rhythm with the lateral stabiliser
out: runs/study_headline_16nm
trials: 5
seconds: 10.0
workers: 2
endurance: docs/study/endurance_headline/endurance.json
models:
  active:
    2.0: [docs/study/policies/headline/spine16_v2.0_seed0.pt, docs/study/policies/headline/spine16_v2.0_seed1.pt, docs/study/policies/headline/spine16_v2.0_seed2.pt]
  rigid:
    2.0: [docs/study/policies/headline/rigid_v2.0_seed0.pt, docs/study/policies/headline/rigid_v2.0_seed1.pt, docs/study/policies/headline/rigid_v2.0_seed2.pt]
