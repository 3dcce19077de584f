# The training gripper's body set to the Robotiq 2F-85's (`... hand=robotiq_2f85`; see
# panda.yaml). From Menagerie's robotiq_2f85: pads 22 x 37.5 mm touching in one or two points
# (ellipsoid pads); the base 0.09 x 0.075 m from above, its face 41 mm behind the pad centres
# and the inner links 20 mm (a depth margin of 30 mm past the pads' top, the probe's choice
# between the two); friction 0.65 (0.6-0.7); grip 60 N; 0.9 kg; the arm's tracking as in
# panda.yaml.
# the wrist: the 2F-85's coupling and the Gen3's bracelet, 0.04-0.075 m in radius (0.06 taken)
# from 0.13 to 0.18 m behind the pads, measured from gen3_2f85's collision meshes.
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
wrist_radius: 0.06
wrist_length: 0.05
# the fingers open 85 mm (Robotiq's stroke), 0.0425 m each
finger_travel: 0.0425
# the spring links (measured on Menagerie's collision hulls, the hand open): their underside
# 12 mm above the pads' top and 5 mm outside their faces, 9 mm inside at 16 mm, 11 at 19,
# 16 at 25; the plate from 12 mm, rising inward at 30 deg, to 16 mm inside the faces
link_inset: 0.016
link_gap: 0.012
# one drive: Menagerie holds the left driver to the right one
coupled_fingers: true
