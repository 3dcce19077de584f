# Push (ours, issue 19): slide a standing cylinder too wide to grasp (6-8 cm; the hand opens
# 5 cm) into a zone on the table, with the hand closed, keeping it upright.
defaults:
  - task_schema
  - _self_

name: push
max_steps: 400
hold_grip: true          # the hand stays closed whatever C says
push_diameter: [0.06, 0.08]
push_distance: [0.08, 0.15]
zone_radius: 0.02
upright_max_deg: 10.0
n_push: 10
reward_push: 0.1
push_shaping: 5.0
push_tip_deg: 30.0
push_lift_limit: 0.01
# Trained from scratch on random heights (no grasp stage to start from).
stage_phases:
  random_height:
    - {name: ppo_gail_bc, frames: 20000000, lr: 2.5e-4, gail: true, bc: true}
    - {name: ppo_gail_bc_2, frames: 20000000, lr: 1.0e-4, gail: true, bc: true}
stage_init_from:
  random_height: null
