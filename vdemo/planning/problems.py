"""Planning problems from sampled scenes (the paper's pick-and-place and clear-and-place).

Pick-and-place: the object and the box lie in opposite halves of the table (split at y=0),
0.15 m apart at least. Clear-and-place: obstacle cylinders on grid cells in a checkerboard
(no two side by side), never in the two rows farthest from the robot; the bottle in those
two rows. Object names are ordered by distance from the robot.
"""

from __future__ import annotations

import numpy as np

from vdemo.planning.abstraction import BOX, Grid, Scene, SceneObject, abstract, restrict
from vdemo.planning.planner import Problem


def pick_and_place_scene(rng: np.random.Generator, grid: Grid, obj: str = "cylinder") -> Scene:
    for _ in range(1000):
        side = rng.choice([-1.0, 1.0])
        ox = rng.uniform(grid.x[0] + 0.02, grid.x[1] - 0.02)
        oy = side * rng.uniform(0.03, grid.y[1] - 0.02)
        bx = rng.uniform(grid.x[0] + 0.05, grid.x[1] - 0.05)
        by = -side * rng.uniform(0.05, abs(grid.y[0]) - 0.05)
        if np.hypot(ox - bx, oy - by) >= 0.15:
            return Scene([SceneObject(obj, ox, oy, 0.02)], box_xy=(bx, by))
    raise RuntimeError("could not sample a pick-and-place scene")


def clear_and_place_scene(rng: np.random.Generator, grid: Grid, obstacles: int, target: str = "bottle") -> Scene:
    rows, cols = grid.rows, grid.cols
    if rows < 3:
        raise ValueError(f"clear-and-place needs at least 3 grid rows, the grid has {rows}")
    br, bc = int(rng.integers(rows - 2, rows)), int(rng.integers(0, cols))
    allowed = [(r, c) for r in range(rows - 2) for c in range(cols) if (r + c) % 2 == (br + bc) % 2]
    if obstacles > len(allowed):
        raise ValueError(f"{obstacles} obstacles do not fit: {len(allowed)} checkerboard cells")
    picks = [allowed[i] for i in rng.choice(len(allowed), size=obstacles, replace=False)]
    picks.sort()
    objects = [SceneObject(f"cyl{i + 1}", *grid.center(r, c), 0.02) for i, (r, c) in enumerate(picks)]
    objects.append(SceneObject(target, *grid.center(br, bc), 0.025))
    bx = grid.x[0] + 0.1
    return Scene(objects, box_xy=(bx, grid.y[1] + 0.12))


def make_problem(domain, scene: Scene, grid: Grid, kind: str, **task_args) -> tuple[Problem, object]:
    """Planner problem (state restricted to the domain's predicates) and the abstraction."""
    abstraction = abstract(scene, grid)
    state = restrict(abstraction, domain.predicates)
    if kind == "pick_and_place":
        tasks = [("pick_and_place", task_args["obj"], task_args["mode"], BOX)]
    elif kind == "clear_and_place":
        tasks = [("clear_and_place", task_args["obj"], BOX)]
    else:
        raise ValueError(f"unknown problem kind {kind!r}")
    return Problem(dict(abstraction.objects), state, tasks), abstraction
