# Root config: `python scripts/train.py task=grasp stage=fixed_height`.
defaults:
  - vdemo_schema
  - task: grasp
  - stage: fixed_height
  - env: default
  - algo: ppo_gail_bc
  - collector: default
  - logger: csv
  - experiment: null   # experiment=<name>: a skill's whole recipe (conf/experiment/)
  - preset: default
  - _self_

seed: 0
num_envs: 1
