"""Planning problems from sampled scenes (the paper's pick-and-place and clear-and-place).

The one scene sampler of the table (``conf/workspace``), for the planner alone (``plan.py``)
and for deployment, which builds the same scene in MuJoCo. Pick-and-place: the object and
the box lie in opposite halves of the table (split at y=0), ``box_spacing`` + 0.07 m apart at
least (the box's half width). Clear-and-place: obstacle cylinders on grid cells in a
checkerboard (no two side by side), never in the two rows farthest from the robot; the
bottle in those two rows; the box beside the table's left edge. Object names are ordered by
distance from the robot.
"""

from __future__ import annotations

import numpy as np

from vdemo.planning.abstraction import BOX, Grid, Scene, SceneObject, abstract, restrict
from vdemo.planning.planner import Problem

BOX_HALF_DIAGONAL = 0.07  # m, beyond box_spacing: the box's floor half width and a margin


def pick_and_place_scene(rng: np.random.Generator, grid: Grid, obj: str = "cylinder", box_spacing: float = 0.15,
                         name: str = "target") -> Scene:
    """One object (named ``name``, of kind ``obj``) and the box."""
    for _ in range(1000):
        side = rng.choice([-1.0, 1.0])
        ox, oy = rng.uniform(grid.x[0] + 0.03, grid.x[1] - 0.03), side * rng.uniform(0.05, grid.y[1] - 0.03)
        bx, by = rng.uniform(grid.x[0] + 0.05, grid.x[1] - 0.05), -side * rng.uniform(0.12, grid.y[1] + 0.05)
        if np.hypot(ox - bx, oy - by) >= box_spacing + BOX_HALF_DIAGONAL:
            return Scene([SceneObject(name, ox, oy, 0.02)], box_xy=(bx, by))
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
    return Scene(objects, box_xy=(grid.x[0] + 0.05, grid.y[1] + 0.15))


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
