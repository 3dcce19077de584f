# Physics, action limits, world regions and grasp signal: every value is documented in
# vdemo/config.py (EnvConfig), with the paper's or the authors' numbers where they exist.
defaults:
  - env_schema
  - _self_
