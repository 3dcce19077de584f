# The training world with the gripper's body drawn anew each episode (ranges and their
# reasons: vdemo/config.py, EmbodimentConfig; the draw: vdemo/envs/embodiment.py).
defaults:
  - env_schema
  - _self_

embodiment:
  enabled: true
