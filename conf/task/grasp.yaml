# Grasp-and-lift (paper §4.5). Reward values are ours: the paper gives none.
defaults:
  - task_schema
  - _self_

name: grasp
max_steps: 400          # 20 s at 0.05 s per decision
grasp_types: [top, side]
reward_grasp: 0.5
reward_lift: 1.0
lift_height: 0.026      # paper
