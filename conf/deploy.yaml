# `python scripts/deploy.py task=pick_and_place object=wine_glass mode=top seed=0`
defaults:
  - deploy_schema
  - robot: panda
  - workspace: table
  - task: pick_and_place      # pick_and_place | clear_and_place | arrange (its HTN domain)
  - _self_

object: cylinder              # cylinder | cube | wine_glass | water_bottle (pick_and_place)
mode: top                     # top | lat
obstacles: 3                  # clear_and_place
wide_obstacles: 0             # clear_and_place: of the obstacles, those too wide to grasp (pushed aside)
arranged: 3                   # arrange: objects pushed into a row of target cells
wide_object: wide_cylinder    # the object config of those too wide to grasp
seed: 0
render: false
out: null                     # video path (default videos/deploy_<task>_<object>_<mode>_<seed>.mp4)
policy: skills                # skills: the trained skills; scripted: the scripted operator as stand-in
stand_ins: []                 # learned operators run by the scripted operator whatever policy says (e.g. [push])
skills: skills
# The runtime's own settings, per operator. What a skill was trained with (M_P, M_theta,
# the decision period, lift height, n_place, zone sizes, upright limit, release patience) is
# read from the skill's config.yaml, never repeated here. Nothing here overrides, vetoes or
# rescales a skill's action (docs/design.md, "Deployment": the rules that did, and why they went).
runtime:
  plans:
    replan: false
    max_replans: 2
  motion:                     # the move primitive and the runtime's own approach motions
    move_speed: 0.01          # m per decision for predefined moves
    carry_speed: 0.0025       # ... and for moves that carry a held object (5 cm/s)
    carry_noslip_iterations: 5  # MuJoCo noslip post-pass while carrying: no frictional creep
    velocity_feedforward: true  # arm servo targets lead by the servo's lag (kd / kp, from the model) x the IK velocity
    turn_speed_deg: 3.0       # degrees per decision for predefined turns
    turn_tolerance_deg: 3.0   # a move has arrived once within this of its orientation
    reach_tolerance: 0.01
    approach_height: 0.2      # pre-grasp hover above the table (training spawn: 0.15-0.38)
    carry_height: 0.25
    carry_lift: 0.2           # docs/paper.md: lift to 0.2 m before carrying
    guided_moves: true        # where the IK would stall on a move's straight line, its posture is led to the goal's joints
    arm_table_clearance: 0.02 # moves keep the arm's links (not the hand) this far above the table top (m; 0: off)
    skill_table_clearance: 0.005  # ... and a learned skill's IK (m; 0: off): nearer, the side pickUps' last links come within 4 cm
  pick:                       # learned skills of the grasp layout (pickUp)
    steps: 400
    approach_clearance: 0.08  # pickUp starts at least this far above the object's top
    grasp_yaw: clearance      # top pickUp: clearance turns the open hand clear of neighbours; keep
    miss_patience: 60         # pickUp fails after this many decisions closed on nothing (0: never)
    side_from_front: 0.08     # side pickUp starts this far from the object on a side whose level grasp the arm reaches, or toward the base (0: where the hand is)
  place:                      # learned skills of the place layout (place)
    steps: 400
    approach: above           # trained: start where the skill's training episodes start (its zone_distance from the box); above: over the box
    region: box               # box: object wholly on the box floor (the effect (at ?o box)); zone: the skill's zone
    drop_distance: 0.02       # "dropped" once G is lost and the object moved this far relative to the hand
  release:                    # the release primitive
    decisions: 10
    retreat_distance: 0.08    # release backs the hand out this far along its approach axis
    # ... at this speed (m per decision; moves: 0.01): the open fingers pass the object just let
    # go within a centimetre, and at a move's speed the Gen3's hand swung 13 mm off its line and
    # tipped a released bottle out of the box (deploy seed 2007, clear-and-place)
    retreat_speed: 0.005
    rise_limit: 0.026         # release fails if the object rose this far with the hand
