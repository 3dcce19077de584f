# A cylinder too wide to grasp (the training hand opens 0.05 m), within the push skill's
# training widths (0.06-0.08 m; a wider one overlaps its diagonal neighbours in clear-and-place).
shape: cylinder
mass: [0.5, 1.0]            # kg, as the training objects
diameter: [0.06, 0.07]
height: [0.06, 0.12]
