"""Planning problems from sampled scenes (the paper's pick-and-place and clear-and-place).

The one scene sampler of the table (``conf/workspace``), for the planner alone (``plan.py``)
and for deployment, which builds the same scene in MuJoCo. Pick-and-place: the object and
the box lie in opposite halves of the table (split at y=0), the object ``box_spacing`` from
the box's walls at least (the paper's 0.15 m from the box). Clear-and-place: obstacle
cylinders on grid cells in a checkerboard (no two side by side), never in the two rows
farthest from the robot; the bottle in those two rows; the box beside the table's left edge.
Object names are ordered by distance from the robot.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vdemo.planning.abstraction import BOX, Grid, Scene, SceneObject, abstract, box_distance, restrict, segment_distance
from vdemo.planning.planner import Problem

MARGIN = 0.005  # m an arrange scene keeps from every limit of a push
DRAWS = 2000  # clear-and-place scenes drawn for one with pushable wide blockers (on the Panda ~2 % of 5 obstacles qualify)


def pick_and_place_scene(rng: np.random.Generator, grid: Grid, obj: str = "cylinder", box_spacing: float = 0.15,
                         name: str = "target") -> Scene:
    """One object (named ``name``, of kind ``obj``) and the box."""
    for _ in range(1000):
        side = rng.choice([-1.0, 1.0])
        ox, oy = rng.uniform(grid.x[0] + 0.03, grid.x[1] - 0.03), side * rng.uniform(0.05, grid.y[1] - 0.03)
        bx, by = rng.uniform(grid.x[0] + 0.05, grid.x[1] - 0.05), -side * rng.uniform(0.12, grid.y[1] + 0.05)
        if box_distance(ox, oy, (bx, by)) >= box_spacing:
            return Scene([SceneObject(name, ox, oy, 0.02)], box_xy=(bx, by))
    raise RuntimeError("could not sample a pick-and-place scene")


def clear_and_place_scene(rng: np.random.Generator, grid: Grid, obstacles: int, target: str = "bottle",
                          wide: int = 0, wide_radius: float = 0.035, reach=None) -> Scene:
    """``wide`` of the obstacles (among those blocking the bottle's left or right side) are
    ``wide_radius`` cylinders, too wide to grasp, named ``wide1``..; no two of them diagonal
    neighbours (they would overlap). With ``reach`` (the push skill's ``PushReach``), only
    blockers that a push can take out of a side's corridor become wide: the scene has a plan."""
    if wide > obstacles:
        raise ValueError(f"{wide} wide obstacles asked for among {obstacles} obstacles")
    for _ in range(DRAWS):  # redrawn until enough obstacles block a side of the target (and can be pushed out)
        scene = _clear_and_place_cylinders(rng, grid, obstacles, target)
        if wide == 0:
            return scene
        chosen = _wide_blockers(scene, grid, target, wide, rng, reach, wide_radius)
        if chosen:
            break
    else:
        raise ValueError(f"no scene of {obstacles} obstacles in {DRAWS} draws has {wide} apart blocking the {target}'s sides"
                         + (" that a push can take out" if reach is not None else ""))
    by_name = {o.name: o for o in scene.objects}
    renamed = {c: f"wide{i + 1}" for i, c in enumerate(sorted(chosen, key=lambda n: (by_name[n].x, by_name[n].y)))}
    objects = [SceneObject(renamed[o.name], o.x, o.y, wide_radius) if o.name in renamed else o for o in scene.objects]
    return Scene(objects, box_xy=scene.box_xy)


def _wide_blockers(scene: Scene, grid: Grid, target: str, wide: int, rng, reach=None,
                   wide_radius: float = 0.035) -> list[str]:
    """``wide`` obstacles blocking the target's left or right side, no two diagonal neighbours
    (none when there are not so many); with ``reach``, each one that a push can take out of
    that side's corridor once it is wide (with MARGIN to spare)."""
    facts = abstract(scene, grid).facts
    blocking = sorted({b for f in facts if f[0] == "after" and f[1] == target and f[2] in ("left", "right")
                       for b in f[3:] if b != "none"})
    if reach is not None:
        blocking = [b for b in blocking if _pushable_out(scene, grid, target, b, reach, wide_radius)]
    by_name = {o.name: o for o in scene.objects}
    chosen: list[str] = []
    for name in rng.permutation(blocking) if blocking else []:
        o = by_name[str(name)]
        if len(chosen) < wide and all(np.hypot(o.x - by_name[c].x, o.y - by_name[c].y) > 2 * grid.cell for c in chosen):
            chosen.append(str(name))
    return chosen if len(chosen) == wide else []


def _pushable_out(scene: Scene, grid: Grid, target: str, name: str, reach, radius: float) -> bool:
    wide = [SceneObject(o.name, o.x, o.y, radius + MARGIN if o.name == name else o.radius + MARGIN)
            for o in scene.objects]
    any_width = dataclasses.replace(reach, widths=(0.0, np.inf))  # the object becomes wide: only the path counts
    facts = abstract(Scene(wide, grasp_width=0.0, push=any_width), grid).facts
    return any(f[0] == "push_out" and f[1] == target and f[3] == name for f in facts)


def _clear_and_place_cylinders(rng: np.random.Generator, grid: Grid, obstacles: int, target: str) -> Scene:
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


def arrange_scene(rng: np.random.Generator, grid: Grid, n: int, reach, grasp_width: float, radius: float = 0.035,
                  tries: int = 2000) -> tuple[Scene, list[tuple[str, str]]]:
    """``n`` objects too wide to grasp (``obj1``..) and as many target cells in one row, as
    far apart as the pushing hand's sweep needs (``reach.sweep``); each object a push
    distance of ``reach`` (``PushReach``) from its target, with its push path free of the
    other objects where they start and where they end. Returns the scene and the (object,
    target cell) tasks, nearest the robot first."""
    spacing = max(2, math.ceil((max(reach.sweep, radius) + radius + 0.01) / grid.cell))
    if spacing * (n - 1) >= grid.cols:
        raise ValueError(f"{n} targets {spacing} cells apart (a hand sweeping {reach.sweep:.3f} m each side) "
                         f"do not fit in a row of {grid.cols} cells")
    for _ in range(tries):
        row = int(rng.integers(0, grid.rows))
        c0 = int(rng.integers(0, grid.cols - spacing * (n - 1)))
        targets = [(row, c0 + spacing * i) for i in range(n)]
        objects = []
        for i, (r, c) in enumerate(targets):
            tx, ty = grid.center(r, c)
            cells = [(rr, cc) for rr in range(grid.rows) for cc in range(grid.cols)
                     if reach.distances[0] + MARGIN <= np.hypot(*np.subtract(grid.center(rr, cc), (tx, ty)))
                     <= reach.distances[1] - MARGIN]
            rr, cc = cells[int(rng.integers(len(cells)))]
            objects.append(SceneObject(f"obj{i + 1}", *grid.center(rr, cc), radius))
        starts = [(o.x, o.y) for o in objects]
        ends = [grid.center(*t) for t in targets]
        if any(np.hypot(*np.subtract(a, b)) < 2 * radius + 0.01 for a, b in _pairs(starts + ends, n)):
            continue
        # checked with MARGIN to spare: the objects settle a few micrometres off their cells
        margin = [SceneObject(o.name, o.x, o.y, o.radius + MARGIN) for o in objects]
        scene = Scene(margin, grasp_width=grasp_width, push=reach)
        try:
            facts = abstract(scene, grid).facts
        except ValueError:
            continue
        names = [grid.symbol(*t) for t in targets]
        if all(("push_to", o.name, t) in facts and _path_clear(o, e, ends, radius + MARGIN, reach)
               for o, t, e in zip(objects, names, ends)):
            return Scene(objects), list(zip((o.name for o in objects), names))
    raise RuntimeError(f"could not sample an arrange scene of {n} objects in {tries} tries")


def _pairs(points, n: int):
    """Pairs that must not overlap: starts with starts and ends with ends, and a start with
    another object's end."""
    starts, ends = points[:n], points[n:]
    yield from ((starts[i], starts[j]) for i in range(n) for j in range(i + 1, n))
    yield from ((ends[i], ends[j]) for i in range(n) for j in range(i + 1, n))
    yield from ((starts[i], ends[j]) for i in range(n) for j in range(n) if i != j)


def _path_clear(o: SceneObject, end, ends, radius: float, reach) -> bool:
    """The push of ``o`` to ``end`` passes the other objects' end cells (pushed there before or after)."""
    a, b = np.array([o.x, o.y]), np.array(end)
    u = (b - a) / max(float(np.linalg.norm(b - a)), 1e-9)
    back = a - u * (radius + reach.behind)
    for e in ends:
        p = np.array(e)
        if np.allclose(p, b):
            continue
        if segment_distance(p, back, b) <= max(radius, reach.sweep) + radius:
            return False
    return True


def make_problem(domain, scene: Scene, grid: Grid, kind: str, **task_args) -> tuple[Problem, object]:
    """Planner problem (state restricted to the domain's predicates) and the abstraction."""
    abstraction = abstract(scene, grid)
    state = restrict(abstraction, domain.predicates)
    if kind == "pick_and_place":
        tasks = [("pick_and_place", task_args["obj"], task_args["mode"], BOX)]
    elif kind == "clear_and_place":
        tasks = [("clear_and_place", task_args["obj"], BOX)]
    elif kind == "arrange":
        tasks = [("arrange", o, cell) for o, cell in task_args["targets"]]
    else:
        raise ValueError(f"unknown problem kind {kind!r}")
    return Problem(dict(abstraction.objects), state, tasks), abstraction
