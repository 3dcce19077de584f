# Kinova Gen3 (7-DoF, position servos) with a Robotiq 2F-85 on its attachment_site, two
# Menagerie models composed by MjSpec attach. Gripper part names are the 2F-85 model's own;
# the loader adds mount.prefix.
defaults:
  - robot_schema
  - _self_

name: gen3_2f85
arm: {menagerie: kinova_gen3, entry: gen3}
gripper_model: {menagerie: robotiq_2f85, entry: 2f85}
mount: {site: attachment_site, prefix: gripper/}
ee_body: base                 # the 2F-85's base: its fingers point along +z, close along y
ee_offset: [0.0, 0.0, 0.131]  # the pads' midpoint with the hand open (Menagerie's pinch site is at 0.145)
approach_axis: [0.0, 0.0, 1.0]
closing_axis: [0.0, 1.0, 0.0]
finger_pads:                  # one or two contact points per pad box (the Panda: five boxes)
  - {body: left_pad, geom_prefix: left_pad}
  - {body: right_pad, geom_prefix: right_pad}
gripper_actuator: fingers_actuator  # one tendon-driven actuator for both linkage fingers
gripper_open: 0.0
gripper_closed: 255.0
# Menagerie's force range (+-5) gives ~45 N per pad and a held 1 kg cylinder slides out;
# the real 2F-85 grips with 20-235 N. +-12 gives ~110 N per pad.
gripper_force_range: [-12.0, 12.0]
# the 2F-85 closes at 20-150 mm/s (Robotiq's datasheet) over its 85 mm stroke; Menagerie's
# servo at 0.6 m/s
gripper_stroke_time: 0.57
arm_joints: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6, joint_7]
arm_actuators: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6, joint_7]
home_key: home                # the arm's key; attach appends the gripper's joints at 0 (open)
max_joint_velocity: 1.5
# Menagerie's Gen3 has no armature (its Panda has 0.1 on every joint; mjlab's Gen3 takes 0.1
# too). Without it, where joint 6 passes 0 (joints 5 and 7 in line) the link between them
# took a 0.4 rad jump within one 2 ms physics step and threw a side-held cube out of the
# hand during the carry (traced on deploy seed 2004).
arm_armature: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
gravity_compensation: true    # as Kinova's controller does
exclude_base_contacts: true  # the base_link and shoulder_link meshes overlap
# Silicone pads touch an object along a line, not at a point: torsional friction as for a line
# of the pads' length L = 37.5 mm at mu = 0.7 (mu L / 4); Menagerie's condim 3 lets a held
# cylinder spin in the pads.
pad_contact: {condim: 4, torsional_friction: 0.007}
# The fingertips held parallel to the palm (a parallel pinch on the pads, as the skills grasp):
# Menagerie's underactuated fingers fold in and pull an object whose centre is behind the pads'
# midpoint into the palm (tests/test_robots.py), where the side-held cylinder tipped and slid.
joint_couplings:
  - {joint: right_spring_link_joint, to: right_driver_joint}
  - {joint: left_spring_link_joint, to: left_driver_joint}
# conf/hand_body/gen3_2f85.yaml: the 2F-85 and the Gen3 wrist behind it, as measured from the
# model (what a skill observing the hand sees)
hand_body: gen3_2f85
