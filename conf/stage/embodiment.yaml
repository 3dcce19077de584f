# Fine-tune of a packaged skill in the randomised-embodiment world (with env=embodiment):
#   python scripts/train.py task=grasp stage=embodiment env=embodiment preset.phase_frames=null
# The packaged weights hold no critic: a first phase trains the value function alone, then
# PPO + BC at a small learning rate. Heights and the top-grasp focus as the packaged skill's.
defaults:
  - stage_schema
  - _self_

name: embodiment
object_height: [0.03, 0.14]
focus: {object_height: [0.11, 0.14], fraction: 0.5, grasp_types: [top]}
init_from: skills/starts/grasp_and_lift_floating
phases:
  - {name: critic_warmup, frames: 192000, lr: 1.0e-4, gail: false, bc: false, actor: false}
  - {name: ppo_bc_embodiment, frames: 1008000, lr: 3.0e-5, gail: false, bc: true}
