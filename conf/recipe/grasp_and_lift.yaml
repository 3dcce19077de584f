# The packaged grasp_and_lift skill's recipe, whole (docs/results.md, "Skills"):
#   python scripts/train.py recipe=grasp_and_lift seed=0 out=runs/grasp_and_lift_seed0
# Curriculum stages 1 and 2 (one height, then the training range), then three PPO+BC phases
# that oversample tall top grasps (half the top-grasp episodes on 0.11-0.14 m). Side grasps
# act with the second focus phase's weights; top grasps with the third focus phase's snapshot
# that ranks best on seeds 100-101 (both grasp types), which the report's seeds 0-4 do not share.
# The packaged lineage stopped that phase after 72 of its 125 updates; here it runs whole and
# every snapshot (every 8 updates) and its end are ranked. 9 M frames in all.
defaults:
  - recipe_schema
  - _self_

name: grasp_and_lift
skill: grasp_and_lift
chain:
  - name: fixed_height
    train: [task=grasp, stage=fixed_height, preset.phase_frames=null,
            "stage.phases=[{name:ppo_gail_bc,frames:1000000,lr:2.5e-4,gail:true,bc:true},{name:ppo_gail_1,frames:1000000,lr:5.0e-5,gail:true,bc:false}]"]
  - name: random_height
    init_from: fixed_height
    train: [task=grasp, stage=random_height, preset.phase_frames=null,
            "stage.phases=[{name:ppo_gail_1,frames:500000,lr:5.0e-5,gail:true,bc:false},{name:ppo_gail_2,frames:500000,lr:1.0e-5,gail:true,bc:false}]"]
  - name: focus1
    init_from: random_height
    train: &focus [task=grasp, stage=random_height, preset.phase_frames=null,
                   "stage.phases=[{name:ppo_bc_focus,frames:2000000,lr:5.0e-5,gail:false,bc:true}]",
                   "stage.focus.object_height=[0.11,0.14]", stage.focus.fraction=0.5, "stage.focus.grasp_types=[top]"]
  - name: focus2
    init_from: focus1
    train: *focus
  - name: focus3
    init_from: focus2
    seed_offset: 1
    train: [task=grasp, stage=random_height, preset.phase_frames=null,
            "stage.phases=[{name:ppo_bc_focus,frames:2000000,lr:5.0e-5,gail:false,bc:true}]",
            "stage.focus.object_height=[0.11,0.14]", stage.focus.fraction=0.5, "stage.focus.grasp_types=[top]",
            logger.snapshot_every=8]
  - name: top_weights
    select: focus3
  - name: package
    package:
      runs: [fixed_height, random_height, focus1, focus2]
      by_grasp_type: {top: top_weights}
  - name: evaluate
    evaluate: {}
