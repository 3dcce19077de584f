# The packaged place skill's recipe, whole (docs/results.md, "Skills"), from the grasp skill
# that recipe=grasp_and_lift made in the same folder:
#   python scripts/train.py recipe=grasp_and_lift seed=0 out=runs/seed0
#   python scripts/train.py recipe=place seed=0 out=runs/seed0
# (recipe.grasp_skill=skills/grasp_and_lift starts from the packaged grasp skill instead.)
# Episodes start from 500 successful grasps of that skill. Two PPO+GAIL+BC phases; then PPO+BC
# without GAIL (its reward summed over 400 steps outweighed the task's) with place shaping,
# 200 scripted demos (the paper's 50 do not cover drops above 0.26 m), and two phases at a
# lower learning rate. The packaged lineage's dead end (a PPO+GAIL phase that the next one did
# not start from) is left out, and all its phases here start from the same grasps (there, the
# last two from two later grasp policies). Reported on 500 grasps of other seeds. 5.1 M frames.
defaults:
  - recipe_schema
  - _self_

name: place
skill: place
chain:
  - name: place_starts
    grasp_states: {policy: "{grasp_skill}", n: 500, seed: 0}
  - name: place_demos200
    demos: [task=place, stage=random_height, demos.n=200]
  - name: place_gail_bc
    starts: place_starts
    train: [task=place, stage=random_height, preset.phase_frames=null,
            "task.stage_phases.random_height=[{name:ppo_gail_bc,frames:500000,lr:2.5e-4,gail:true,bc:true}]"]
  - name: place_gail_bc_2
    init_from: place_gail_bc
    starts: place_starts
    train: [task=place, stage=random_height, preset.phase_frames=null,
            "task.stage_phases.random_height=[{name:ppo_gail_bc_2,frames:600000,lr:1.0e-4,gail:true,bc:true}]"]
  - name: place_shaped
    init_from: place_gail_bc_2
    starts: place_starts
    train: [task=place, stage=random_height, preset.phase_frames=null, task.place_shaping=2.0,
            "task.stage_phases.random_height=[{name:ppo_bc_shaped,frames:1000000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: place_demos
    init_from: place_shaped
    starts: place_starts
    train: [task=place, stage=random_height, preset.phase_frames=null, task.place_shaping=2.0,
            "algo.demos={out}/place_demos200",
            "task.stage_phases.random_height=[{name:ppo_bc_demos200,frames:1000000,lr:1.0e-4,gail:false,bc:true}]"]
  - name: place_low_lr
    init_from: place_demos
    starts: place_starts
    train: [task=place, stage=random_height, preset.phase_frames=null, task.place_shaping=2.0,
            "algo.demos={out}/place_demos200",
            "task.stage_phases.random_height=[{name:ppo_bc_low_lr,frames:1000000,lr:5.0e-5,gail:false,bc:true}]"]
  - name: place_low_lr_2
    init_from: place_low_lr
    starts: place_starts
    train: [task=place, stage=random_height, preset.phase_frames=null, task.place_shaping=2.0,
            "algo.demos={out}/place_demos200",
            "task.stage_phases.random_height=[{name:ppo_bc_low_lr_2,frames:1000000,lr:5.0e-5,gail:false,bc:true}]"]
  - name: report_starts
    grasp_states: {policy: "{grasp_skill}", n: 500, seed: 7}
  - name: package
    package:
      runs: [place_gail_bc, place_gail_bc_2, place_shaped, place_demos, place_low_lr, place_low_lr_2]
  - name: evaluate
    evaluate: {grasp_states: report_starts}
