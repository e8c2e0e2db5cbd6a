# The headline comparison at a spine torque limit of 7 N m: three training seeds per model
# (config/sweeps/headline.yaml; seed 0 of each is released), each speed-conditioned policy
# commanded to every target speed, through the node graph, bags kept under out/.
# python -m stoch2_analysis.study --file config/study/headline_7nm.yaml
title: Spine (7 N m spine motors) versus rigid, learned rhythm with the lateral stabiliser
out: runs/study_headline_7nm
speeds: [0.5, 1.0, 1.5, 2.0, 2.5]
trials: 3
seconds: 10.0
workers: 2
endurance: docs/study/endurance_headline/endurance.json
models:
  active:
    - docs/study/policies/headline/spine7_seed0.pt
    - docs/study/policies/headline/spine7_seed1.pt
    - docs/study/policies/headline/spine7_seed2.pt
  rigid:
    - docs/study/policies/headline/rigid_seed0.pt
    - docs/study/policies/headline/rigid_seed1.pt
    - docs/study/policies/headline/rigid_seed2.pt
