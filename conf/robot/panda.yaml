# Franka Emika Panda with its own hand, from MuJoCo Menagerie: one model. The robot configs
# are the only place in the code base that names joints, bodies, geoms or actuators
# (schema: vdemo/robot_config.py).
defaults:
  - robot_schema
  - _self_

name: panda
arm: {menagerie: franka_emika_panda, entry: panda}
ee_body: hand                 # the gripper base: its pose and velocities feed the policy
ee_offset: [0.0, 0.0, 0.1034] # IK frame: between the fingertips, in ee_body coordinates
approach_axis: [0.0, 0.0, 1.0]  # ee_body axis the fingers point along
closing_axis: [0.0, 1.0, 0.0]   # ee_body axis the fingers slide along
finger_pads:                  # geoms whose contacts give G: body + default-class prefix
  - {body: left_finger, class_prefix: fingertip_pad_collision}
  - {body: right_finger, class_prefix: fingertip_pad_collision}
gripper_actuator: actuator8
gripper_open: 255.0
gripper_closed: 0.0
# Menagerie's hand squeezes with ~2 N at 4 cm; a real Franka hand holds 70 N: stiffer servo
gripper_gain: 0.549           # gainprm[0]: 0.04 m * 3500 / 255
gripper_bias: [0.0, -3500.0, -100.0]
# the Franka Hand's fingers move at up to 0.1 m/s of opening (libfranka's limit) over its 80 mm;
# Menagerie's servo, stiffened, snaps them shut at 1.7 m/s
gripper_stroke_time: 0.8
arm_joints: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
arm_actuators: [actuator1, actuator2, actuator3, actuator4, actuator5, actuator6, actuator7]
home_key: home
max_joint_velocity: 1.5       # rad/s, mink velocity limit per arm joint
gravity_compensation: true    # the arm controller cancels gravity (Franka does)
hand_body: panda             # conf/hand_body/panda.yaml: what a skill observing the hand sees
