# Place (paper §4.6). Reward values and zone tolerances are ours: the paper gives none.
defaults:
  - task_schema
  - _self_

name: place
max_steps: 400
reward_place: 0.1
n_place: 10
zone_distance: 0.2      # paper
zone_radius: 0.02
zone_tolerance: 0.01
upright_max_deg: 10.0
grasp_states: data/grasp_states/scripted
