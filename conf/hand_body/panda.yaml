# The training gripper's body set to the Franka hand's, for evaluations that hold it fixed
# (`python scripts/evaluate.py ... hand=panda`; vdemo/envs/embodiment.py, load_hand_body).
# From Menagerie's franka_emika_panda: the fingertip pads, 17 x 17 mm boxes (patch contact);
# the hand seen from above 0.21 x 0.064 m (Robot.hand_half_extents); the fingers 10 mm
# in front of the hand's face beyond the pads; pad friction 1.0; the grip of a real Franka
# hand, 70 N; 0.7 kg. The weld's time constant is the arm's tracking, not the hand's: 0.01 s,
# stiffer than the training gripper's 0.02 s, as the arms with the servo feed-forward trail
# their targets by 0.3-2.5 mm (docs/results.md, "How far the arms trail their targets").
# the wrist (link7 and the flange) 0.044 m in radius from the hand's back, 0.1 to 0.16 m
# behind the pads, measured from the model's collision meshes about the approach axis.
pad_half_width: 0.0085
pad_half_length: 0.0085
palm_half_x: 0.105
palm_half_y: 0.032
depth_margin: 0.01
pad_friction: 1.0
finger_force: 70.0
hand_mass: 0.7
weld_timeconst: 0.01
point_pads: false
wrist_radius: 0.044
wrist_length: 0.06
# the fingers open 0.04 m each (Menagerie's finger joints 0-0.04: 80 mm)
finger_travel: 0.04
# no inner links: the Panda's fingers are straight plates behind their pads
link_inset: 0.0
link_gap: 0.0
# one drive: Menagerie holds finger_joint2 to finger_joint1
coupled_fingers: true
