# The push skill's recipe (ours, issue 19), as far as it has been run:
#   python scripts/train.py recipe=push seed=0 out=runs/push_seed0
# From scratch on random heights with the 50 scripted demos (data/demos/push_scripted): a
# PPO+GAIL+BC phase, then PPO+BC without GAIL, whose reward per step (0.010) had outweighed the
# task's (0.003) by the end of the first phase, as in place; then the aim shaping
# (task.push_aim_shaping, see vdemo/envs/push.py) after a critic warm-up for its reward, BC on
# the closed-loop operator's demos, in three steps of
# ~1.6 M frames (each from the last, lr 1e-4 decayed to ~0 in each); then two steps in the
# randomised-embodiment world. 11.3 M frames. The packaged skill's first two steps learned
# from the open-loop operator's demos (commit ecdd2bb), and with the start-potential bug that
# vdemo/envs/push.py fixed since; a rerun uses today's. The demos in data/demos are the
# closed-loop operator's of commit 6eb8765, which turned the hand up to 180 degrees to its
# push yaw: today's operator turns to the nearer of the two yaws of the closed hand, and BC
# toward its demos took the first embodiment step's success from 0.75 to 0.3 in 200 k frames.
defaults:
  - recipe_schema
  - _self_

name: push
skill: push
chain:
  - name: push_gail_bc
    train: [task=push, stage=random_height, preset.phase_frames=null,
            "task.stage_phases.random_height=[{name:ppo_gail_bc,frames:2000000,lr:2.5e-4,gail:true,bc:true}]"]
  - name: push_bc
    init_from: push_gail_bc
    train: [task=push, stage=random_height, preset.phase_frames=null,
            "task.stage_phases.random_height=[{name:ppo_bc,frames:1200000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: push_aim
    init_from: push_bc
    train: [task=push, stage=random_height, preset.phase_frames=null, task.push_aim_shaping=3.0,
            "task.stage_phases.random_height=[{name:critic_warmup,frames:160000,lr:1.0e-4,gail:false,bc:false,actor:false},{name:ppo_bc_aim,frames:1440000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: push_aim_2
    init_from: push_aim
    train: [task=push, stage=random_height, preset.phase_frames=null, task.push_aim_shaping=3.0,
            "task.stage_phases.random_height=[{name:ppo_bc_aim_2,frames:1600000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: push_aim_3
    init_from: push_aim_2
    train: [task=push, stage=random_height, preset.phase_frames=null, task.push_aim_shaping=3.0,
            "task.stage_phases.random_height=[{name:ppo_bc_aim_3,frames:1600000,lr:1.0e-4,gail:false,bc:true}]"]
  # the transfer (issue 16): the same training world with the hand's body drawn per episode
  # (env=embodiment: palm up to the Panda's and the 2F-85's size, pads, friction, force, mass,
  # tracking lag), a critic warm-up for the new world, then two steps of PPO+BC
  - name: push_embodiment
    init_from: push_aim_3
    train: [task=push, stage=random_height, preset.phase_frames=null, env=embodiment, task.push_aim_shaping=3.0,
            "task.stage_phases.random_height=[{name:critic_warmup,frames:96000,lr:1.0e-4,gail:false,bc:false,actor:false},{name:ppo_bc_emb,frames:1600000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: push_embodiment_2
    init_from: push_embodiment
    train: [task=push, stage=random_height, preset.phase_frames=null, env=embodiment, task.push_aim_shaping=3.0,
            "task.stage_phases.random_height=[{name:ppo_bc_emb_2,frames:1600000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: package
    package:
      runs: [push_gail_bc, push_bc, push_aim, push_aim_2, push_aim_3, push_embodiment, push_embodiment_2]
  - name: evaluate
    evaluate: {}
