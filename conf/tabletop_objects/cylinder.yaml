# A deployment object: `python scripts/deploy.py object=cylinder` (the file name is the object). Schema: vdemo/object_config.py.
shape: cylinder
mass: [0.5, 1.0]            # kg (paper §5)
diameter: [0.03, 0.04]      # m, as the training cylinders
height: [0.06, 0.12]
