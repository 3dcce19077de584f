# A sweep on this machine through submitit's local executor: the jobs run as separate
# processes side by side (on a 2-core machine give each 1 worker: collector.workers=1).
#   python scripts/train.py -m hydra/launcher=local seed=0,1
defaults:
  - submitit_local

timeout_min: 120
cpus_per_task: 2
