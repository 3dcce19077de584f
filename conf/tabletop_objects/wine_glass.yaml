# Foot, stem and bowl of a 0.17 m glass with a 0.04 m bowl radius, turned about z; scaled as a whole.
shape: revolution
mass: [0.5, 1.0]
scale: [0.8, 1.0]           # paper §5
profile: [[0.0, 0.035], [0.004, 0.035], [0.008, 0.006], [0.07, 0.005], [0.085, 0.025], [0.11, 0.039],
          [0.14, 0.040], [0.17, 0.036]]   # (z, r) in m
shell_from: 0.085           # the bowl above this height is a 2 mm wall (hollow)
