# Grasp weights meant to carry the transfer to arms without the side-descent hold (issue 16):
# the side fine-tunes of docs/results.md ("Embodiment fine-tunes" and the sections after it)
# as one resumable chain from the packaged skill, and top weights that observe velocities the
# same way:
#   python scripts/train.py recipe=grasp_and_lift_transfer seed=0 out=runs/transfer_seed0
# Run whole at cea51f3 with a level-closing step (side_level) after side_probe: not packaged,
# its side cells without the hold far below the packaged skill's with it (docs/results.md,
# "The transfer recipe, run whole"). side_upright, side_rim, side_lift and side_lift_rim
# replaced it; each was run by hand at 069162e / 7886aa4 with these settings
# and seeds (seed 0 + the offsets), from that run's side_closing_2 snapshot 80, not yet as one
# chain (side_lift from side_rim's final weights, which the recipe's init_from takes too);
# side_upright's probe ranked without the Panda's wrist, which conf/hand_body/panda.yaml has
# since 7886aa4 (docs/results.md, "Without the level rule, then with a wrist and a rim").
# Its end, snapshot 64 of side_lift_rim: side cells with the hold off Panda 193, gen3_2f85
# 153, panda_2f85 190 / 200 on the layout of 001f685 (196 / 146 / 189 before); side 93.6 % in
# the paper's world (side_rim: 99.0). Continued with a rim in half the episodes (side_mix) or a
# wrist reaching 0.2 m back (side_forearm), it lost on every robot: not steps here
# (docs/results.md, "The box's spacing").
# Run whole with the hand's descriptor (`env.observe_hand=true`, c1dd0ab): side cells with the
# hold off Panda 199 (seeds 5-9: 200), gen3_2f85 156, panda_2f85 190 / 200, the Panda's 8 cells
# with all five assists off 378 / 400; the paper's world (without the rim its report kept until
# 4e41977) top 95.1 %, side 94.9 % (docs/results.md, "The transfer recipe with the hand in every
# step", "The paper's world without the rim").
# side_world, side_glass and top_world were run by hand at 83ca7b6 / 36dcfa0 / f438b7e with
# these settings and seeds (seed 0 + the offsets; side_world from side_lift_rim snapshot 16,
# which side_weights chose), then written here; side_glass_probe chose snapshot 32 and
# top_weights snapshot 32 (100 % on seeds 100-101, tied with 48). Those weights: paper's world
# top 99.9 % +- 0.3, side 99.5 % +- 0.8 (seeds 0-4 x 200; docs/results.md, "... the hand-observing
# skill at real hand speed"). top_links was run by hand at 19572e0 from those top weights
# (seed 16, the demos of demos_dm) and top_links_probe's choice made by hand: snapshot 64 (99 %
# on the probe, tied with the final weights, which the paper's world on seeds 100-101 put at 96.8
# against 99.2 %): the packaged top weights since (docs/results.md, "Inner links, coupled fingers
# and the target's floor"). Not yet run as one chain.
# Every side step trains in the randomised-embodiment world with half the episodes on the
# training gripper's body, half starting over the object, a weld as stiff as the arms', and
# each decision's mean velocity observed (env.velocity=decision_mean, the demos recorded so
# too). The side snapshots are ranked on the deployment-like probe (the Panda's hand body,
# over the object, the strict side task and the run's own settings) on seed 7, which the
# report's seeds 0-4 do not share.
defaults:
  - recipe_schema
  - _self_

name: grasp_and_lift_transfer
skill: grasp_and_lift
select_episodes: 100
select_seeds: 1
select_first_seed: 7
select_grasp_types: [side]
chain:
  - name: demos_dm
    demos: [task=grasp, stage=random_height, env.velocity=decision_mean]
  - name: side_dm
    train: &side [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
                  env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
                  "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
                  "stage.phases=[{name:critic_warmup,frames:192000,lr:1.0e-4,gail:false,bc:false,actor:false},{name:ppo_bc_dm,frames:1200000,lr:2.0e-5,gail:false,bc:true}]"]
  - name: side_closing
    init_from: side_dm
    train: &closing [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
                     env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
                     "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
                     task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
                     "stage.phases=[{name:ppo_bc_closing,frames:1600000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_closing_2
    init_from: side_closing
    train: *closing
  - name: side_probe
    select: side_closing_2
    probe: {hand: panda, start: overhead, grasp_task: strict}
  - name: side_upright
    init_from: side_probe
    seed_offset: 3
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
            task.lift_upright_max_deg=8, env.world.object_box_fraction=0.3,
            "stage.phases=[{name:ppo_bc_upright,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_upright_probe
    select: side_upright
    probe: {hand: panda, start: overhead, grasp_task: strict}
  - name: side_rim
    init_from: side_upright_probe
    seed_offset: 4
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
            task.lift_upright_max_deg=8, env.world.object_box_fraction=0.4, env.world.rim_fraction=0.5,
            "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]",
            "stage.phases=[{name:ppo_bc_rim,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_lift
    init_from: side_rim
    seed_offset: 6
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
            task.lift_upright_max_deg=5, task.lift_height=0.05, env.world.object_box_fraction=0.4,
            env.world.rim_fraction=0.5, "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]",
            "stage.phases=[{name:ppo_bc_lift,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_lift_probe
    select: side_lift
    probe: {hand: panda, start: overhead, grasp_task: strict}
  - name: side_lift_rim
    init_from: side_lift_probe
    seed_offset: 7
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
            task.lift_upright_max_deg=5, task.lift_height=0.05, env.world.object_box_fraction=0.4,
            env.world.rim_fraction=1.0, "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]",
            "stage.phases=[{name:ppo_bc_lift_rim,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_weights
    select: side_lift_rim
    probe: {hand: panda, start: overhead, grasp_task: strict}
  - name: side_world  # the own body's episodes are the paper's world (its cylinders, a spawn start, its task)
    init_from: side_weights
    seed_offset: 13
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
            task.lift_upright_max_deg=5, task.lift_height=0.05, env.world.object_box_fraction=0.4,
            env.world.rim_fraction=1.0, "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]",
            env.world.own_body_papers_world=true,
            "stage.phases=[{name:ppo_bc_world,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_world_probe
    select: side_world
    probe: {hand: panda, start: overhead, grasp_task: strict}
  - name: side_glass  # and the drawn bodies' episodes with deployment objects and the arms' opening
    init_from: side_world_probe
    seed_offset: 14
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[side]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            task.side_centre_offset=0.5, task.type_at_closing=true, logger.snapshot_every=16,
            task.lift_upright_max_deg=5, task.lift_height=0.05, env.world.object_box_fraction=0.4,
            env.world.rim_fraction=1.0, "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]",
            env.world.own_body_papers_world=true, "env.world.tabletop_objects=[wine_glass,water_bottle]",
            env.world.tabletop_fraction=0.4, "env.embodiment.finger_travel=[0.025,0.045]",
            "stage.phases=[{name:ppo_bc_glass,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: side_glass_probe
    select: side_glass
    probe: {hand: panda, start: overhead, grasp_task: strict}
  - name: top_dm
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[top]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            env.world.overhead_fraction=0.5, init_from=skills/starts/grasp_and_lift_floating/top,
            "stage.phases=[{name:critic_warmup,frames:192000,lr:1.0e-4,gail:false,bc:false,actor:false},{name:ppo_bc_dm,frames:1200000,lr:2.0e-5,gail:false,bc:true}]"]
  - name: top_world  # top grasps in the same world: the paper's in the own body's episodes, wrists, objects
    init_from: top_dm
    seed_offset: 15
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[top]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.01,0.03]", env.world.overhead_fraction=0.5,
            env.world.own_body_papers_world=true, "env.world.tabletop_objects=[wine_glass,water_bottle]",
            env.world.tabletop_fraction=0.4, "env.embodiment.finger_travel=[0.025,0.045]",
            "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]", logger.snapshot_every=16,
            "stage.phases=[{name:ppo_bc_top_world,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: top_weights  # in the paper's world on seeds 100-101; ties go to the earlier snapshot
    select: top_world
    probe: {start: spawn, grasp_task: paper, embodiment: fixed, grasp_types: [top], episodes: 200, seeds: 2, first_seed: 100}
  - name: top_links  # and drawn bodies with inner links, fingers at one opening, welds as stiff as 0.005 s
    init_from: top_weights
    seed_offset: 16
    train: [task=grasp, stage=embodiment, env=embodiment, preset.phase_frames=null, "task.grasp_types=[top]",
            env.velocity=decision_mean, "algo.demos={out}/demos_dm", env.embodiment.training_fraction=0.5,
            "env.embodiment.weld_timeconst=[0.005,0.03]", env.world.overhead_fraction=0.5,
            env.world.own_body_papers_world=true, "env.world.tabletop_objects=[wine_glass,water_bottle]",
            env.world.tabletop_fraction=0.5, "env.embodiment.finger_travel=[0.025,0.045]",
            "env.embodiment.wrist_radius=[0.03,0.07]", "env.embodiment.wrist_length=[0.04,0.1]",
            "env.embodiment.link_inset=[0.0,0.02]", "env.embodiment.link_gap=[0.005,0.02]",
            env.embodiment.coupled_fraction=0.75, logger.snapshot_every=16,
            "stage.phases=[{name:critic_warmup,frames:192000,lr:1.0e-4,gail:false,bc:false,actor:false},{name:ppo_bc_top_links,frames:1200000,lr:3.0e-5,gail:false,bc:true}]"]
  - name: top_links_probe  # the 2F-85's body (links, coupled fingers) over a glass, on seed 7
    select: top_links
    probe: {hand: robotiq_2f85, start: overhead, objects: [wine_glass], grasp_types: [top], episodes: 100, seeds: 1, first_seed: 7}
  - name: package
    package:
      runs: [side_dm, side_closing, side_closing_2, side_upright, side_rim, side_lift, side_lift_rim, side_world, side_glass]
      weights: side_glass_probe
      by_grasp_type: {top: top_links_probe}
  - name: evaluate  # the paper's world: its task and cylinders, spawn starts, the training gripper's body
    evaluate: {start: spawn, grasp_task: paper, embodiment: fixed}
