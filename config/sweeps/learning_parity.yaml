# The new trainer on the settings of the pre-worker trainer's baseline (3 seeds x 0.3 M steps,
# 2 workers, defaults otherwise): docs/training.md compares the curves.
out: runs/sweeps/learning_parity
settings:
  steps: 300000
  envs: 2
grid:
  seed: [0, 1, 2]
