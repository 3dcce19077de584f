# @package _global_
# The paper's budget: 20 M frames per phase, a 64,000-frame buffer, 64 environments.
preset:
  name: paper
  phase_frames: null      # the stage's phases say 20 M each
collector:
  num_envs: 64
  frames_per_batch: 64000
