# The one table both the planner and the deployment use, in the robot-base frame (x ahead of
# the base, y to its left, the table top at z = 0). The authors give x 0.125-0.351 m from a
# workspace origin 0.3 m ahead of the base (at 0.125 m the Panda cannot reach down).
x: [0.425, 0.651]
y: [-0.2, 0.2]
cell: 0.04                  # the authors' grid cell
corridor: null              # side-approach corridor depth in rows (null: to the front edge)
corridor_width: 3           # side-approach corridor width in columns (hand width + margin)
object_spacing: 0.1         # docs/paper.md: objects 0.1 m apart, 0.15 m from the box
box_spacing: 0.15
home_xy: [0.55, 0.0]        # where the hand starts and returns
disposal_xy: [0.25, -0.55]  # off the table (|y| > 0.45): dropped obstacles fall to the floor; within every arm's reach
