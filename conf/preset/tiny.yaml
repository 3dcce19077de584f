# @package _global_
# Smoke test and CI: two small updates per phase, small networks.
preset:
  name: tiny
  phase_frames: 512
  max_phase_frames: 512   # also over a recipe's phases
collector:
  num_envs: 4
  frames_per_batch: 256
algo:
  ppo: {minibatch: 64, epochs: 1, hidden: [32, 32]}
  gail: {hidden: [16, 16]}
  bc: {minibatch: 64, batches_per_update: 2}
recipe: {select_episodes: 2, select_seeds: 1, evaluate_episodes: 2, evaluate_seeds: 2, max_grasp_states: 4, max_demos: 2}
