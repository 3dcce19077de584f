# `python scripts/evaluate_tasks.py experiment=pick_and_place` (paper Tables 1-2) or
# `experiment=clear_and_place` (Table 3); split with Hydra multirun, e.g.
# `python scripts/evaluate_tasks.py -m experiment=pick_and_place objects=[cylinder],[cube]`.
defaults:
  - deploy
  - evaluate_tasks_schema     # after deploy: it extends deploy's schema with the keys below
  - _self_

experiment: pick_and_place
objects: [cylinder, wine_glass, cube, water_bottle]
modes: [top, lat]
obstacle_counts: [1, 2, 3, 4, 5]
seeds: 5
first_seed: 0                 # seeds first_seed .. first_seed + seeds - 1
episodes: 10                  # per seed: the paper's 10 x 5
