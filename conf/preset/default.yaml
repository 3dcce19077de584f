# @package _global_
# Finishes a stage on a 2-core machine in under an hour: 1 M frames per phase at the
# ~2,700 frames/s (collection in 2 worker processes + a bfloat16 update) measured there
# (scripts/bench_train.py), 16k-frame buffers. With 20x fewer
# frames than the paper, behavioural cloning gets the policy's full learning rate
# (bc.strength 1.0 instead of 0.125) and the Gaussian starts at std e^-1, so the demos can
# shape the policy within the budget; preset=paper keeps the paper's values.
preset:
  name: default
  phase_frames: 1000000
collector:
  num_envs: 16            # 8 in each worker; 32 learned less per frame (docs/results.md, Training speed)
  workers: 2
  frames_per_batch: 16000
algo:
  update_dtype: auto      # bfloat16 on a CPU with AMX or AVX-512 BF16, float32 elsewhere
  ppo: {init_log_std: -1.0}
  bc: {strength: 1.0}
