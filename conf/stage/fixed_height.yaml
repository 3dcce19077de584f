# Curriculum stage 1 (paper §4.7): one cylinder height, three phases.
defaults:
  - stage_schema
  - _self_

name: fixed_height
object_height: [0.08, 0.08]
phases:
  - {name: ppo_gail_bc, frames: 20000000, lr: 2.5e-4, gail: true, bc: true}
  - {name: ppo_gail_1, frames: 20000000, lr: 5.0e-5, gail: true, bc: false}
  - {name: ppo_gail_2, frames: 20000000, lr: 1.0e-5, gail: true, bc: false}
