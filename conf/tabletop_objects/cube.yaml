shape: box
mass: [0.5, 1.0]
edge: [0.035, 0.04]         # m (paper §5)
