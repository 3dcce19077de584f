# A 0.2 m bottle: body, shoulder, neck, cap; radii are fractions of the drawn radius.
shape: revolution
mass: [0.5, 1.0]
diameter: [0.04, 0.05]      # paper §5
profile: [[0.0, 0.92], [0.005, 1.0], [0.13, 1.0], [0.16, 0.55], [0.175, 0.32], [0.2, 0.32]]
