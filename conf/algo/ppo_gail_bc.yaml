# PPO + GAIL + BC. Values not named by the paper are ML-Agents' defaults (see vdemo/config.py).
defaults:
  - algo_schema
  - _self_
