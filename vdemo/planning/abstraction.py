"""Symbolic abstraction of a table scene: one function from object poses to planner facts.

The runtime calls ``abstract`` on the live simulation after every operator; problem
generators call it on sampled scenes. Frame: the robot's base frame, x away from the robot,
y to its left. The table area is a grid of ``cell``-sized squares (rows along x, row 0 nearest
the robot; columns along y), ringed by one row/column of off-table approach cells.

Rules:
- An object is ``at`` the cell containing its centre; a cell is ``free`` when no object's
  centre lies in it. A held object is ``holding`` and at no cell.
- ``front_of(l, f)``: f is the cell in front of l (one row nearer the robot);
  ``left_of(l, a)`` / ``right_of(l, a)``: the next cell at +y / -y (the paper's derived
  locations front(l), left(l), right(l)). ``near(a, l)`` for those approach cells, and for
  ``box_approach`` and ``box``. ``reachable`` holds between all workspace locations.
- **Blocked from a side.** A side grasp from side d (left/right) of object o needs a corridor
  free: the approach cell a = d(cell(o)) and the cells in front of it, ``corridor`` rows deep
  (to the front edge when None) and ``corridor_width`` columns wide centred on a's column,
  since the hand arrives from the robot's side. Every other object whose centre lies in that
  corridor blocks the side; they are removed nearest the robot first. A side in the object's
  ``unreachable`` (the runtime's IK: the arm reaches no level grasp from there) is neither
  free nor cleared.
  A top grasp needs the two cells beside o along the closing axis (±y) free for the fingers:
  an object there blocks the front.
- ``left_free/right_free/front_free(o)`` hold when the side has no blocker; the blocker
  chain ``next_blocker(o, d, b)``, ``after(o, d, b, b2)`` (``none`` ends it) lets the
  clear-and-place domain remove them one by one.
- **Grasp or push.** With ``Scene.grasp_width`` set, ``graspable(o)`` holds for objects whose
  narrowest part (``SceneObject.grip_width``: a glass's stem) is no wider than it (the width
  the grasp skill's hand opens in training); with ``Scene.push``
  set, ``pushable(o)`` for the objects a push skill can slide (wider than ``grasp_width``:
  the push skill's training objects), and ``push_to(o, l)`` for each free cell ``l`` whose
  centre lies at a trained push distance from o, with the push's swept corridor (as wide as
  o or the hand, whichever is wider, from behind o where the hand starts to l) free of other
  objects. ``push_out(o, d, b, l)``:
  pushing blocker b of side d of o to l takes it out of that side's corridor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DIRECTIONS = ("left", "right", "front")
HOME, BOX, BOX_APPROACH, DISPOSAL = "home", "box", "box_approach", "disposal"
BOX_INNER = (0.12, 0.12)  # m, half sizes of the box floor: room for a hand that holds from the side
BOX_WALL = (0.005, 0.02)  # m, thickness, height: a tray, so a side-held object's wrist clears the rim


def box_distance(x: float, y: float, box_xy) -> float:
    """From (x, y) to the box's outside, seen from above (0 inside it)."""
    dx = max(abs(x - box_xy[0]) - BOX_INNER[0] - BOX_WALL[0], 0.0)
    dy = max(abs(y - box_xy[1]) - BOX_INNER[1] - BOX_WALL[0], 0.0)
    return float(np.hypot(dx, dy))


@dataclass(frozen=True)
class SceneObject:
    name: str
    x: float
    y: float
    radius: float
    movable: bool = True
    grip_width: float | None = None  # the narrowest width a grasp closes on (None: 2 x radius)
    unreachable: frozenset = frozenset()  # sides ("left", "right") the arm reaches no side grasp from


@dataclass
class Grid:
    """The table's cells; its frame is the caller's (``conf/workspace``: the robot base's)."""

    x: tuple[float, float]
    y: tuple[float, float]
    cell: float = 0.04
    corridor: int | None = None  # rows in front of the approach cell (None: to the front edge)
    corridor_width: int = 3  # columns, centred on the approach column

    @classmethod
    def from_workspace(cls, ws) -> "Grid":
        """The grid of a table config (``conf/workspace``)."""
        return cls(cell=float(ws.cell), x=tuple(ws.x), y=tuple(ws.y), corridor=ws.corridor,
                   corridor_width=int(ws.corridor_width))

    @property
    def rows(self) -> int:
        return max(1, math.ceil((self.x[1] - self.x[0]) / self.cell - 1e-9))

    @property
    def cols(self) -> int:
        return max(1, math.ceil((self.y[1] - self.y[0]) / self.cell - 1e-9))

    def index(self, x: float, y: float) -> tuple[int, int] | None:
        r = math.floor((x - self.x[0]) / self.cell)
        c = math.floor((y - self.y[0]) / self.cell)
        return (r, c) if 0 <= r < self.rows and 0 <= c < self.cols else None

    def center(self, r: int, c: int) -> tuple[float, float]:
        return self.x[0] + (r + 0.5) * self.cell, self.y[0] + (c + 0.5) * self.cell

    @staticmethod
    def symbol(r: int, c: int) -> str:
        return f"c{r + 1}_{c + 1}"  # ring cells (index -1) become c0_*


@dataclass(frozen=True)
class PushReach:
    """What a push skill was trained on: its objects' widths and push distances (m)."""

    widths: tuple[float, float]
    distances: tuple[float, float]
    behind: float = 0.05  # m behind the object the hand starts, beyond its radius
    sweep: float = 0.045  # m, half the width the pushing hand sweeps (its closing axis lies across the push)


@dataclass
class Scene:
    objects: list[SceneObject]
    box_xy: tuple[float, float] | None = None
    held: str | None = None
    robot_at: str = HOME
    # the table's home and disposal points (conf/workspace); None where nothing moves there
    disposal_xy: tuple[float, float] | None = None
    home_xy: tuple[float, float] | None = None
    grasp_width: float | None = None  # None: every object is graspable
    push: PushReach | None = None  # None: nothing is pushable


@dataclass
class Abstraction:
    facts: set[tuple[str, ...]]
    objects: dict[str, str]  # symbol -> type
    locations: dict[str, tuple[float, float]]  # location symbol -> xy in the robot frame
    cells: dict[str, str] = field(default_factory=dict)  # object -> cell symbol


def abstract(scene: Scene, grid: Grid) -> Abstraction:
    R, C = grid.rows, grid.cols
    names = [o.name for o in scene.objects]
    if len(set(names)) != len(names):
        raise ValueError(f"scene objects need unique names: {names}")
    locations = {grid.symbol(r, c): grid.center(r, c) for r in range(-1, R + 1) for c in range(-1, C + 1)}
    locations[HOME], locations[DISPOSAL] = scene.home_xy, scene.disposal_xy
    if scene.box_xy is not None:
        locations[BOX] = locations[BOX_APPROACH] = tuple(scene.box_xy)
    facts: set[tuple[str, ...]] = set()
    occupant: dict[tuple[int, int], SceneObject] = {}
    cell_of: dict[str, tuple[int, int]] = {}
    for o in scene.objects:
        if o.name == scene.held:
            facts.add(("holding", o.name))
        else:
            idx = grid.index(o.x, o.y)
            if idx is None:
                raise ValueError(f"object {o.name} at ({o.x:.3f}, {o.y:.3f}) is outside the grid")
            if idx in occupant:
                raise ValueError(f"objects {occupant[idx].name} and {o.name} share cell {grid.symbol(*idx)}")
            occupant[idx], cell_of[o.name] = o, idx
            facts.add(("at", o.name, grid.symbol(*idx)))
        if o.movable:
            facts.add(("movable", o.name))
        if scene.grasp_width is None or _grip_width(o) <= scene.grasp_width:
            facts.add(("graspable", o.name))
    facts.add(("at", "robot", scene.robot_at))
    for r in range(-1, R + 1):
        for c in range(-1, C + 1):
            here = grid.symbol(r, c)
            if (r, c) not in occupant:
                facts.add(("free", here))
            for rel, (rr, cc) in (("front_of", (r - 1, c)), ("left_of", (r, c + 1)), ("right_of", (r, c - 1))):
                if -1 <= rr <= R and -1 <= cc <= C:
                    facts.add((rel, here, grid.symbol(rr, cc)))
                    facts.add(("near", grid.symbol(rr, cc), here))
    if scene.box_xy is not None:
        facts.add(("near", BOX_APPROACH, BOX))
    facts.add(("drop_zone", DISPOSAL))
    facts |= {("reachable", a, b) for a in locations for b in locations}
    for o in scene.objects:
        if o.name not in cell_of:
            continue
        for d in DIRECTIONS:
            if d in o.unreachable:
                continue  # neither free nor to be cleared: no plan takes it from there
            chain = blockers(cell_of[o.name], d, occupant, grid, exclude=o.name)
            if not chain:
                facts.add((f"{d}_free", o.name))
            facts.add(("next_blocker", o.name, d, chain[0] if chain else "none"))
            for b, b2 in zip(chain, chain[1:] + ["none"]):
                facts.add(("after", o.name, d, b, b2))
    facts |= push_facts(scene, grid, occupant, cell_of)
    objects = {n: "item" for n in names}
    objects.update({loc: "location" for loc in locations})
    return Abstraction(facts, objects, locations, {n: grid.symbol(*rc) for n, rc in cell_of.items()})


def blockers(rc, direction: str, occupant: dict, grid: Grid, exclude: str) -> list[str]:
    """Objects blocking ``direction`` of the object at cell ``rc``, nearest the robot first."""
    r, c = rc
    if direction == "front":
        cells = [(r, c - 1), (r, c + 1)]
    else:
        ac = c + 1 if direction == "left" else c - 1
        depth = r + 1 if grid.corridor is None else min(r, grid.corridor) + 1
        half = grid.corridor_width // 2
        cells = [(r - i, ac + j) for i in range(depth) for j in range(-half, half + 1)]
    found = [occupant[x] for x in cells if x in occupant and occupant[x].name != exclude]
    return [o.name for o in sorted(found, key=lambda o: (o.x, o.y))]


def push_facts(scene: Scene, grid: Grid, occupant: dict, cell_of: dict) -> set[tuple[str, ...]]:
    """``pushable``, ``push_to`` and ``push_out`` (module docstring)."""
    reach, facts = scene.push, set()
    if reach is None:
        return facts
    for o in scene.objects:
        width = 2 * o.radius
        if o.name not in cell_of or not o.movable or width < reach.widths[0] or width > reach.widths[1]:
            continue
        if scene.grasp_width is not None and _grip_width(o) <= scene.grasp_width:
            continue  # a glass's bounding box may be wide: its stem is not
        facts.add(("pushable", o.name))
        others = [p for p in scene.objects if p.name != o.name and p.name in cell_of]
        here = np.array([o.x, o.y])
        for (r, c) in ((r, c) for r in range(grid.rows) for c in range(grid.cols)):
            if (r, c) in occupant:
                continue
            end = np.array(grid.center(r, c))
            dist = float(np.linalg.norm(end - here))
            if not reach.distances[0] <= dist <= reach.distances[1]:
                continue
            u = (end - here) / dist
            back = here - u * (o.radius + reach.behind)
            if all(segment_distance(np.array([p.x, p.y]), back, end) > max(o.radius, reach.sweep) + p.radius
                   for p in others):
                facts.add(("push_to", o.name, grid.symbol(r, c)))
    for obj, rc in cell_of.items():
        for d in DIRECTIONS:
            chain = blockers(rc, d, occupant, grid, exclude=obj)
            for b in chain:
                if ("pushable", b) not in facts:
                    continue
                for f in [f for f in facts if f[0] == "push_to" and f[1] == b]:
                    moved = dict(occupant)
                    del moved[cell_of[b]]
                    idx = _cell_index(f[2])
                    moved[idx] = next(o for o in scene.objects if o.name == b)
                    if b not in blockers(rc, d, moved, grid, exclude=obj) and idx != rc:
                        facts.add(("push_out", obj, d, b, f[2]))
    return facts


def _grip_width(o: SceneObject) -> float:
    return 2 * o.radius if o.grip_width is None else o.grip_width


def _cell_index(symbol: str) -> tuple[int, int]:
    r, c = symbol[1:].split("_")
    return int(r) - 1, int(c) - 1


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point ``p`` to the segment ``a``-``b`` (xy)."""
    ab = b - a
    t = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def restrict(abstraction: Abstraction, predicates) -> set[tuple[str, ...]]:
    """Facts whose predicate the domain declares (the blocker chain exists only in domains
    that clear obstacles)."""
    return {f for f in abstraction.facts if f[0] in predicates}
