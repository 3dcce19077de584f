# @package _global_
# Finishes a stage on a 2-core machine in about an hour (see docs/training.md for the
# measured frames/s this is sized from).
preset:
  name: default
  phase_frames: 1000000
collector:
  num_envs: 16
  frames_per_batch: 16000
