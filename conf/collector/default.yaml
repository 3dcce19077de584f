# One training process steps num_envs environments together (VdemoVecEnv).
defaults:
  - collector_schema
  - _self_
