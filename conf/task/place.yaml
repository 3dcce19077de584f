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
# Place trains on random heights from the start (paper §4.7): phase 1 PPO+GAIL+BC, phase 2
# PPO+GAIL, from end states of the trained grasp policy, not from a grasp checkpoint.
stage_phases:
  random_height:
    - {name: ppo_gail_bc, frames: 20000000, lr: 2.5e-4, gail: true, bc: true}
    - {name: ppo_gail_1, frames: 20000000, lr: 5.0e-5, gail: true, bc: false}
  embodiment:   # the fine-tune of the packaged place skill (conf/stage/embodiment.yaml)
    - {name: critic_warmup, frames: 192000, lr: 1.0e-4, gail: false, bc: false, actor: false}
    - {name: ppo_bc_embodiment, frames: 1008000, lr: 3.0e-5, gail: false, bc: true}
stage_init_from:
  random_height: null
  embodiment: skills/place
grasp_policy: latest:grasp/random_height   # whose successful grasps give the starts (checkpoint, latest:..., or a skill folder)
