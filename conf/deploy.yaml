# `python scripts/deploy.py task=pick_and_place object=wine_glass mode=top seed=0`
defaults:
  - deploy_schema
  - robot: panda
  - task: pick_and_place      # pick_and_place | clear_and_place (its HTN domain)
  - _self_

object: cylinder              # cylinder | cube | wine_glass | water_bottle (pick_and_place)
mode: top                     # top | lat
obstacles: 3                  # clear_and_place
seed: 0
render: false
out: null                     # video path (default videos/deploy_<task>_<object>_<mode>_<seed>.mp4)
policy: skills                # skills: the trained skills; scripted: the scripted operator as stand-in
skills: skills
runtime:
  replan: false
  max_replans: 2
  control_timestep: 0.05      # as in training
  max_translation: 0.005      # M_P, as in training
  max_rotation_deg: 1.0       # M_theta
  move_speed: 0.01            # m per decision for predefined moves
  carry_speed: 0.0025         # ... and for moves that carry a held object (5 cm/s)
  carry_noslip_iterations: 5  # MuJoCo noslip post-pass while carrying: no frictional creep
  turn_speed_deg: 3.0         # degrees per decision for predefined turns
  turn_tolerance_deg: 3.0     # a move has arrived once within this of its orientation
  grasp_yaw: clearance        # top pickUp: clearance turns the open hand clear of neighbours; keep
  reach_tolerance: 0.01
  approach_height: 0.2        # pre-grasp hover above the table (training spawn: 0.15-0.38)
  approach_clearance: 0.08    # pickUp starts at least this far above the object's top
  carry_height: 0.25
  lift_height: 0.2            # docs/paper.md: lift 0.2 m before carrying
  lift_success: 0.026         # pickUp succeeds as in training: lifted 0.026 m while grasped
  pick_steps: 400
  side_descend_tilt_deg: 45.0 # side pickUp: no descent until the hand has turned this far from down (0: off)
  top_close_centring: 0.005   # top pickUp: close only once the object's centre is this near the pads' middle (m; 0: off)
  top_pick_holds_grip: true   # top pickUp: the hand stays closed once both pads hold the object
  miss_patience: 60           # pickUp fails after this many decisions closed on nothing (0: never)
  place_steps: 400
  place_speed_scale: 0.5      # place moves at this fraction of M_P and M_theta (1: as trained)
  place_holds_grip: true      # place keeps the hand closed (release is its own operator); false: the skill's C
  release_decisions: 10
  retreat_distance: 0.08      # release backs the hand out this far along its approach axis
  release_patience: 3         # decisions without G before "dropped", as in training ...
  drop_distance: 0.02         # ... once the object has also moved this far relative to the hand
  n_place: 10                 # place success as in training
  place_region: box           # box: object wholly on the box floor (the effect (at ?o box)); zone: as in training
  zone_radius: 0.02           # place_region=zone: base centre within this of the box centre
  zone_tolerance: 0.01
  upright_max_deg: 10.0
  disposal_xy: [0.35, -0.6]   # off the table: dropped obstacles fall to the floor
  home_xy: [0.55, 0.0]
workspace:
  x: [0.425, 0.651]           # authors' x 0.125-0.351 m, from a workspace origin 0.3 m ahead of the base
  y: [-0.2, 0.2]
  cell: 0.04
  object_spacing: 0.1         # docs/paper.md: objects 0.1 m apart, 0.15 m from the box
  box_spacing: 0.15
