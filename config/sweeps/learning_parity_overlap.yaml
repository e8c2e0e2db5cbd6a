# The overlapped update (TrainConfig.overlap) against the on-policy schedule, on the settings
# of config/sweeps/learning_parity.yaml (3 seeds x 0.3 M steps, 2 workers, defaults
# otherwise): docs/training.md compares the curves.
out: runs/sweeps/learning_parity_overlap
settings:
  steps: 300000
  envs: 2
grid:
  overlap: [false, true]
  seed: [0, 1, 2]
