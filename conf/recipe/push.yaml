# The push skill's recipe (ours, issue 19), as far as it has been run:
#   python scripts/train.py recipe=push seed=0 out=runs/push_seed0
# From scratch on random heights with the 50 scripted demos (data/demos/push_scripted): a
# PPO+GAIL+BC phase, then PPO+BC without GAIL, whose reward per step (0.010) had outweighed the
# task's (0.003) by the end of the first phase, as in place; then the aim shaping
# (task.push_aim_shaping, see vdemo/envs/push.py) after a critic warm-up for its reward, BC on
# the closed-loop operator's demos, in three steps of
# ~1.6 M frames (each from the last, lr 1e-4 decayed to ~0 in each). 8.0 M frames. The
# packaged skill's first two steps learned from the open-loop operator's demos (commit ecdd2bb),
# and with the start-potential bug that vdemo/envs/push.py fixed since; a rerun uses today's.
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
  - name: package
    package:
      runs: [push_gail_bc, push_bc, push_aim, push_aim_2, push_aim_3]
  - name: evaluate
    evaluate: {}
