# `python scripts/plan.py domain=clear_and_place problem.obstacles=5 seed=0`
defaults:
  - plan_schema
  - domain: pick_and_place
  - workspace: table
  - _self_

seed: 0
skills: skills            # the skill repository folder
problem:
  object: cylinder        # pick-and-place target
  mode: top               # pick-and-place grasp: top | lat
  obstacles: 3            # clear-and-place obstacle cylinders
  wide_obstacles: 0       # clear-and-place: of them, too wide to grasp (pushed aside)
  arranged: 3             # arrange: objects pushed into a row
planner:
  max_depth: 500
  max_expansions: 200000
