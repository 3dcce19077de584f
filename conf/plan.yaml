# `python scripts/plan.py domain=clear_and_place problem.obstacles=5 seed=0`
defaults:
  - plan_schema
  - domain: pick_and_place
  - _self_

seed: 0
skills: skills            # the skill repository folder
problem:
  object: cylinder        # pick-and-place target
  mode: top               # pick-and-place grasp: top | lat
  obstacles: 3            # clear-and-place obstacle cylinders
  grid:
    cell: 0.04            # authors' grid cell
    x: [0.125, 0.351]     # authors' table half, robot frame
    y: [-0.2, 0.2]
    corridor: null        # side-approach corridor depth in rows (null: to the front edge)
    corridor_width: 3     # side-approach corridor width in columns (hand width + margin)
planner:
  max_depth: 500
  max_expansions: 200000
