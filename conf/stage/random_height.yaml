# Curriculum stage 2 (paper §4.7): heights across the training range, two PPO+GAIL phases,
# starting from the latest fixed_height result of the same task.
defaults:
  - stage_schema
  - _self_

name: random_height
object_height: [0.03, 0.14]
init_from: latest:grasp/fixed_height
phases:
  - {name: ppo_gail_1, frames: 20000000, lr: 5.0e-5, gail: true, bc: false}
  - {name: ppo_gail_2, frames: 20000000, lr: 1.0e-5, gail: true, bc: false}
