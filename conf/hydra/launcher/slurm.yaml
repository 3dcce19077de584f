# A sweep on SLURM through submitit, one job per sweep point (pip install -e ".[cluster]"):
#   python scripts/train.py -m hydra/launcher=slurm hydra.launcher.partition=cpu seed=0,1,2 algo.gail.strength=0.01,0.025
# Every key of hydra-submitit-launcher's submitit_slurm can be overridden the same way
# (hydra.launcher.account=..., .qos=..., .additional_parameters={...}).
defaults:
  - submitit_slurm

partition: null          # the cluster's default partition
timeout_min: 120         # a recipe phase takes about an hour on 2 cores
cpus_per_task: 2         # the default preset's 2 collector workers (the update runs while they wait)
mem_gb: 8
array_parallelism: 20    # jobs of the sweep running at once
