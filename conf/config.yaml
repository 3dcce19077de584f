# Root config: `python scripts/train.py task=grasp stage=fixed_height`.
defaults:
  - vdemo_schema
  - task: grasp
  - stage: fixed_height
  - env: default
  - algo: ppo_gail_bc
  - logger: csv
  - recipe: null   # recipe=<name>: a skill's whole recipe (conf/recipe/)
  - preset: default
  - collector: local   # after the preset: collector=ray sets its own worker count
  - _self_

seed: 0
num_envs: 1
