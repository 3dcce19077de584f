# @package _global_
# Smoke test and CI: two small updates per phase, small networks.
preset:
  name: tiny
  phase_frames: 512
collector:
  num_envs: 4
  frames_per_batch: 256
algo:
  ppo: {minibatch: 64, epochs: 1, hidden: [32, 32]}
  gail: {hidden: [16, 16]}
  bc: {minibatch: 64, batches_per_update: 2}
