# Franka Emika Panda without its hand (panda_nohand) and a Robotiq 2F-85 on its flange.
defaults:
  - robot_schema
  - _self_

name: panda_2f85
arm: {menagerie: franka_emika_panda, entry: panda_nohand}
gripper_model: {menagerie: robotiq_2f85, entry: 2f85}
mount: {site: attachment_site, prefix: gripper/}
ee_body: base
ee_offset: [0.0, 0.0, 0.131]  # the pads' midpoint with the hand open
approach_axis: [0.0, 0.0, 1.0]
closing_axis: [0.0, 1.0, 0.0]
finger_pads:
  - {body: left_pad, geom_prefix: left_pad}
  - {body: right_pad, geom_prefix: right_pad}
gripper_actuator: fingers_actuator
gripper_open: 0.0
gripper_closed: 255.0
gripper_force_range: [-12.0, 12.0]  # as for gen3_2f85: the real hand's force, not Menagerie's +-5
# the 2F-85 closes at 20-150 mm/s (Robotiq's datasheet) over its 85 mm stroke; Menagerie's
# servo at 0.6 m/s
gripper_stroke_time: 0.57
arm_joints: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
arm_actuators: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
home_key: home
max_joint_velocity: 1.5
gravity_compensation: true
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
hand_body: robotiq_2f85      # conf/hand_body/robotiq_2f85.yaml: what a skill observing the hand sees
