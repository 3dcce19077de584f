# The training gripper's body set to the 2F-85 on the Kinova Gen3 (`... hand=gen3_2f85`; see
# robotiq_2f85.yaml, whose hand this is): the same pads, base, friction, grip and mass; the
# wrist is the Gen3's. Measured from gen3_2f85's collision meshes at the home key about the
# approach axis (0.02 m slices): the bracelet 0.14-0.18 m behind the pads, 0.082 m at most
# from the axis (0.075 on its interface side); then 0.035 m to 0.28 m; spherical_wrist_1,
# 0.28-0.36 m, 0.05-0.127 m on one side (it turns with joint 6). The cylinder taken: 0.08 m in
# radius from the base's back (0.13 m behind the pads) for 0.2 m, to 0.33 m behind them.
# panda_2f85 keeps robotiq_2f85.yaml: the Panda's link7 behind the 2F-85 reaches 0.088 m on one
# side at 0.14-0.18 m, its link5 and link6 (0.2-0.3 m) lie on the other.
pad_half_width: 0.011
pad_half_length: 0.01875
palm_half_x: 0.045
palm_half_y: 0.0375
depth_margin: 0.03
pad_friction: 0.65
finger_force: 60.0
hand_mass: 0.9
weld_timeconst: 0.01
point_pads: true
wrist_radius: 0.08
wrist_length: 0.2
# the fingers open 85 mm (Robotiq's stroke), 0.0425 m each
finger_travel: 0.0425
# the spring links (measured on Menagerie's collision hulls, the hand open): their underside
# 12 mm above the pads' top and 5 mm outside their faces, 9 mm inside at 16 mm, 11 at 19,
# 16 at 25; the plate from 12 mm, rising inward at 30 deg, to 16 mm inside the faces
link_inset: 0.016
link_gap: 0.012
# one drive: Menagerie holds the left driver to the right one
coupled_fingers: true
