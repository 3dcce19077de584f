"""Execute an HTN plan on a simulated arm. Every operator runs through the skill repository:
a learned skill through its policy (by its observation layout: the adapter builds what the
skill observed in training), a primitive through its callable (which calls ``move_to`` or
``open_gripper`` here), a symbolic operator of the domain file as bookkeeping; an operator
that none of these can run is an ``ExecutionError``, never a silent success. After every
operator, read the symbolic state from the live scene, check the operator's effects, and
replan on a mismatch when allowed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from vdemo import geometry as geo
from vdemo.config import ConfigError
from vdemo.deploy.adapter import SkillAdapter, SkillFrame
from vdemo.deploy.arm import POSTURE_COST
from vdemo.deploy.grasp_yaw import clear_grasp_yaw
from vdemo.deploy.tabletop import box_floor_height
from vdemo.envs.embodiment import hand_descriptor
from vdemo.envs.observations import UP, base_centre, lifted, set_down, within_zone
from vdemo.planning.abstraction import (
    BOX,
    BOX_APPROACH,
    BOX_INNER,
    DISPOSAL,
    Abstraction,
    Grid,
    Scene,
    SceneObject,
    abstract,
    restrict,
)
from vdemo.planning.logic import format_atom, substitute
from vdemo.planning.planner import NoPlan, Planner, PlanningError, Problem
from vdemo.skills.repository import scene_reach

MAX_GRIP_DECISIONS = 40  # 2 s: longer than any hand's stroke


class ExecutionError(RuntimeError):
    """A plan step names an operator that the runtime cannot run."""


@dataclass
class OperatorOutcome:
    step: str
    success: bool
    decisions: int
    seconds: float
    reason: str = ""


@dataclass
class EpisodeResult:
    plan: list[str]
    outcomes: list[OperatorOutcome] = field(default_factory=list)
    success: bool = False
    replans: int = 0
    failed_operator: str = ""


class Runtime:
    def __init__(self, dcfg, robot, model, data, grid: Grid, objects: dict, box_xy, policies: dict,
                 on_step=None, repository=None, table=None):
        """``objects``: name -> ObjectSpec; ``policies``: learned operator -> callable(observation,
        target_pose) -> env action (8), with a ``reset(observation, target_pose)``;
        ``repository``: the ``SkillRepository`` whose operators the plans use; ``table``: the
        workspace config (its home and disposal locations)."""
        self.cfg, self.robot, self.model, self.data = dcfg, robot, model, data
        self.grid, self.objects, self.box_xy, self.policies = grid, objects, tuple(box_xy), policies
        self.repository, self.domain, self.table = repository, None, table
        self._period = None
        if robot is not None:  # the arm's servo targets lead by its lag (motion.velocity_feedforward)
            robot.velocity_feedforward = bool(dcfg.motion.velocity_feedforward)
        self.robot_at = "home"
        self.held: str | None = None
        self.on_step = on_step
        self.locations: dict = {}
        self._unreachable: dict = {}  # (object, xy in mm) -> sides the arm reaches no side grasp from
        self._check_hand()

    # ---- sensing ---------------------------------------------------------------------
    def object_xyz(self, name: str) -> np.ndarray:
        return self.data.xpos[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)].copy()

    def sense(self) -> Abstraction:
        placed, table_objects = {}, []
        bx, by = self.box_xy
        for name, spec in self.objects.items():
            x, y, z = self.object_xyz(name)
            if name == self.held:
                table_objects.append(SceneObject(name, x, y, spec.half_extents[0], grip_width=spec.narrowest_width))
            elif abs(x - bx) <= BOX_INNER[0] and abs(y - by) <= BOX_INNER[1] and z < 0.15:
                placed[name] = BOX
            elif z < geo.OFF_TABLE_Z or self.grid.index(x, y) is None:
                placed[name] = DISPOSAL
            else:
                table_objects.append(SceneObject(name, x, y, spec.half_extents[0], grip_width=spec.narrowest_width,
                                                 unreachable=self.unreachable_sides(name)))
        if self.table is None:
            raise ExecutionError("the runtime senses the scene only with the table config (Runtime(table=...))")
        scene = Scene(table_objects, box_xy=self.box_xy, held=self.held, robot_at=self.robot_at,
                      disposal_xy=tuple(self.table.disposal_xy), home_xy=tuple(self.table.home_xy),
                      **scene_reach(self.repository, self.robot.hand_half_extents[0]))
        ab = abstract(scene, self.grid)
        for name, loc in placed.items():
            ab.facts.add(("at", name, loc))
            ab.facts.add(("movable", name))
            ab.objects[name] = "item"
        self.locations = ab.locations
        return ab

    def unreachable_sides(self, obj: str) -> frozenset:
        """The side (``left``: +y, ``right``: -y) of ``obj`` from which the arm reaches no level
        grasp at its centre, starting from the hover over the cell on that side (where a plan's
        move leaves the hand), when it reaches one from the other; for the planner. A side
        pickUp starts on a side the arm reaches (``_side_pickup_start``), so a plan that had
        cleared the other side sent the hand into the obstacles it left (traced: 5 of the
        Gen3's 50 clear-and-place episodes). Found once per object position."""
        if self.robot is None:
            return frozenset()
        xy0 = self.object_xyz(obj)[:2]
        cell = self.grid.index(*xy0)
        if cell is None:
            return frozenset()
        key = (obj, *np.round(1000 * xy0).astype(int).tolist())
        if key not in self._unreachable:
            r, c = cell
            down, tol = self.down_quat(), self.cfg.motion.reach_tolerance
            reached = {}
            for side, dc in (("left", 1), ("right", -1)):
                xy = np.array(self.grid.center(r, c + dc))
                joints, err = self.robot.goal_joints(np.array([*xy, self._hover_height(xy)]), down)[0]
                approach = np.array([0.0, -float(dc)])  # from the left the hand moves toward -y
                errors = self._level_side_errors(obj, down, start=joints) if err < tol else [np.inf, np.inf]
                along = [e for e, a in zip(errors, self._across_closing(down)) if a @ approach > 0.9]
                reached[side] = bool(along) and along[0] < tol
            one = [s for s, ok in reached.items() if not ok] if sum(reached.values()) == 1 else []
            self._unreachable[key] = frozenset(one)
        return self._unreachable[key]

    # ---- motions ---------------------------------------------------------------------
    def _decide(self):
        self.robot.step(max(1, round(self.control_timestep / self.model.opt.timestep)))
        if self.on_step is not None:
            self.on_step(self)

    def _grip(self, close: bool) -> None:
        """Open or close the hand and wait ``release.decisions``, longer while its fingers still
        move (a real hand's stroke takes 0.6-0.8 s, ``robot.gripper_stroke_time``)."""
        self.robot.command_gripper(close)
        for i in range(MAX_GRIP_DECISIONS):
            if i >= self.cfg.release.decisions and not self.robot.gripper_moving():
                break
            self._decide()

    def _hand_quat(self) -> np.ndarray:
        """The end-effector body's current orientation (moves that keep it)."""
        return self.robot.data.xquat[self.robot.ids.ee_body].copy()

    def move_to_pose(self, pos, body_quat, max_decisions: int = 200, speed: float | None = None) -> bool:
        """A straight line to the pose: min-jerk, the orientation slerped. Where the IK would
        stall on it (``Robot.predict_line``), the IK's posture is led to the joints of the goal
        instead (``_guide``); every other move runs as the line alone."""
        start, _ = self.robot.site_pose()
        q0 = self._hand_quat()
        pos, body_quat = np.asarray(pos, float), np.asarray(body_quat, float)
        dist = float(np.linalg.norm(pos - start))
        turn = _rotation_deg(q0, body_quat)
        n = max(1, int(np.ceil(dist / (speed or self.cfg.motion.move_speed))), int(np.ceil(turn / self.cfg.motion.turn_speed_deg)))
        alphas = [_min_jerk(min(i / n, 1.0)) for i in range(1, max(max_decisions, n) + 1)]
        targets = [(start + a * (pos - start), _slerp(q0, body_quat, a)) for a in alphas]
        postures, cost = self._guide(targets, alphas, n) if self.cfg.motion.guided_moves else (None, POSTURE_COST)
        for i, (p, q) in enumerate(targets):
            self.robot.solve_ik(p, q, self.control_timestep, posture=None if postures is None else postures[i],
                                posture_cost=cost, extra_limits=self.robot.move_limits)
            self._decide()
            if (alphas[i] >= 1.0 and np.linalg.norm(self.robot.site_pose()[0] - pos) < self.cfg.motion.reach_tolerance
                    and _same_rotation(self._hand_quat(), body_quat, self.cfg.motion.turn_tolerance_deg)):
                return True
        return False

    def _guide(self, targets, alphas, n: int):
        """(postures, posture cost) for a move along ``targets``: (None, the default) where the
        IK reaches the line's end by itself; else the posture led along the joints from where
        the IK is to joints found for the pose on the robot alone (``Robot.goal_joints``), at
        the lightest cost that reaches (``motion.guided_moves``). Traced on the Gen3: from home
        to the far corner its line stalled 11 mm short, a wrist joint near its limit; carrying
        a side-held bottle to the box its base joint reached its limit, the hand shook at the
        stall and the bottle slid out."""
        dt, tol = self.control_timestep, self.cfg.motion.reach_tolerance
        pos, quat = targets[-1]
        table = self.robot.move_limits
        if (self.robot.predict_line(targets[:n], dt, extra_limits=table) < tol / 2
                or self.robot.predict_line(targets, dt, extra_limits=table) < tol):
            return None, POSTURE_COST
        j0 = self.robot.ik_joints()
        for goal, err in self.robot.goal_joints(pos, quat):
            if err >= tol:
                break
            postures = [j0 + a * (goal - j0) for a in alphas]
            for cost in (POSTURE_COST, 10 * POSTURE_COST, 100 * POSTURE_COST):
                if self.robot.predict_line(targets, dt, postures, cost, extra_limits=table) < tol:
                    return postures, cost
        return None, POSTURE_COST

    def _place_start(self, box_xy: np.ndarray) -> np.ndarray:
        """``place.approach=trained``: where the place skill's training episodes start, its
        task.zone_distance from the zone horizontally (on the way from the hand to the box), at
        the carry height; over the box, the zone straight below was a start it never saw."""
        learned = [n for n, sk in self.repository.skills.items() if sk.kind == "learned" and sk.observation_layout == "place"]
        if len(learned) != 1:
            raise ExecutionError(f"place.approach=trained needs one learned place skill; the repository has {learned}")
        distance = float(self.trained(learned[0]).task.zone_distance)
        away = self.robot.site_pose()[0][:2] - box_xy
        norm = np.linalg.norm(away)
        away = away / norm if norm > 1e-6 else np.array([-1.0, 0.0])
        return np.array([*(box_xy + distance * away), self.cfg.motion.carry_height])

    def down_quat(self):
        return self.robot.body_quat_from_train(np.array([1.0, 0.0, 0.0, 0.0]))

    def location_pose(self, loc: str):
        x, y = self.locations[loc]
        if loc == BOX:
            return np.array([x, y, self.cfg.motion.carry_height]), None
        if loc == BOX_APPROACH and self.cfg.place.approach == "trained":
            return self._place_start(np.array([x, y])), None
        if loc in (BOX_APPROACH, DISPOSAL):
            return np.array([x, y, self.cfg.motion.carry_height]), None
        return np.array([x, y, self._hover_height(np.array([x, y]))]), self.down_quat()

    def _hover_height(self, xy: np.ndarray) -> float:
        """The approach height, or where an object under the hand's footprint stands taller,
        as high as pickUp starts over it (pick.approach_clearance above its top): the 2F-85's
        rigid fingers landed on a 0.2 m bottle's cap at the 0.2 m approach height, and a
        pickUp that first lifts the hand starts its skill with the arm still moving. Where the
        arm cannot point down that high (the Gen3 over the far corner), just high enough for
        the fingertips to clear the top (by reach_tolerance)."""
        top = -np.inf
        reach = max(self.robot.hand_half_extents)
        for name, spec in self.objects.items():
            p = self.object_xyz(name)
            if np.linalg.norm(p[:2] - xy) < reach + max(spec.half_extents[:2]):
                top = max(top, p[2] + spec.half_extents[2])
        z = self.cfg.motion.approach_height
        if top + self.robot.tip_reach + self.cfg.motion.reach_tolerance <= z:
            return z
        start = top + self.cfg.pick.approach_clearance
        if self.robot.reach_error(np.array([*xy, start]), self.down_quat()) < self.cfg.motion.reach_tolerance:
            return start
        return top + self.robot.tip_reach + self.cfg.motion.reach_tolerance

    # ---- operators -------------------------------------------------------------------
    def run_operator(self, step: tuple) -> OperatorOutcome:
        name, args = step[0], step[1:]
        t0 = time.perf_counter()
        decisions = [0]
        counter = self.on_step

        def count(rt):
            decisions[0] += 1
            if counter is not None:
                counter(rt)

        run = self.runner(name)
        self.on_step = count
        try:
            result = run(*args)
        finally:
            self.on_step = counter
        ok, reason = result if isinstance(result, tuple) else (bool(result), "")
        return OperatorOutcome(format_atom(step), ok, decisions[0], time.perf_counter() - t0, reason)

    def runner(self, name: str):
        """How operator ``name`` runs (see the module docstring); ``ExecutionError`` if it cannot."""
        skill = self.repository.skills.get(name) if self.repository is not None else None
        if skill is None:
            if self.domain is not None and name in self.domain.symbolic:
                return lambda *args: (True, "symbolic")
            where = self.repository.root if self.repository is not None else "no repository"
            raise ExecutionError(f"operator {name}: no skill in {where} and not a symbolic operator of the domain")
        if skill.kind == "primitive":
            fn = skill.resolve_callable()
            return lambda *args: fn(self, *args)
        run = LEARNED_RUNNERS.get(skill.observation_layout)
        if run is None or name not in self.policies:  # an untrained skill runs only with a stand-in policy
            why = (f"has observation layout {skill.observation_layout!r}, which no runner builds" if run is None else
                   "is not trained" if not skill.trained else "has no policy loaded")
            raise ExecutionError(f"operator {name}: the learned skill in {skill.folder} {why}")
        params = [v.lstrip("?") for v, _ in skill.operator.parameters]
        return lambda *args: getattr(self, run)(name, **dict(zip(params, args)))

    def trained(self, op: str):
        """The training config of operator ``op``'s learned skill: its M_P, M_theta, decision
        period and success thresholds are the runtime's for that skill."""
        return self.repository.skills[op].training_config()

    def _skill_terms(self, trained) -> dict:
        """What a skill's action and observation mean, from its training config: M_P, M_theta,
        the decision period, the target's height range (the training region's, in the skill
        frame whose z is the table top), its velocities, and with ``env.observe_hand`` this
        robot's hand descriptor (``robot.hand_body``)."""
        hand = hand_descriptor(self.robot.hand_body) if trained.env.observe_hand else None
        w = trained.env.world
        return {"max_translation": trained.env.action.max_translation,
                "max_rotation_deg": trained.env.action.max_rotation_deg,
                "control_timestep": trained.env.physics.control_timestep,
                "target_height": (float(w.region_low[2]), float(w.region_high[2])),
                "velocity": trained.env.velocity, "hand": hand}

    def _check_hand(self) -> None:
        """A robot without ``hand_body`` cannot run a skill that observes the hand: said at the
        start, not at that skill's first decision."""
        if self.repository is None or self.robot is None:
            return
        observing = [name for name, skill in self.repository.skills.items()
                     if skill.kind == "learned" and name in self.policies and skill.training_config().env.observe_hand]
        if observing and self.robot.hand_body is None:
            raise ConfigError(f"robot.hand_body: robot {self.robot.cfg.name} names no hand body (conf/hand_body/), "
                              f"and skill {observing[0]} observes the hand (env.observe_hand)")

    @property
    def control_timestep(self) -> float:
        """The decision period of the learned skills (they must agree); the runtime's own
        motions decide at the same rate."""
        if self._period is None:
            learned = {n: s for n, s in self.repository.skills.items() if s.kind == "learned" and s.trained}
            periods = {n: self.trained(n).env.physics.control_timestep for n in learned}
            if len(set(periods.values())) != 1:
                raise ExecutionError(f"the learned skills decide at different periods {periods}; the runtime needs one")
            self._period = next(iter(periods.values()))
        return self._period

    def move_to(self, loc2: str):
        """The ``move`` primitive: to ``loc2``'s approach pose (lifting first when holding)."""
        # MuJoCo's soft friction lets a held object creep along the pads under its weight (a
        # top-held bottle slid 2 mm/s and fell during the carry); carries run with the noslip
        # post-pass, which removes that creep. The skills keep the physics they were trained
        # in: with noslip, place tips a cylinder that can no longer slide up in the fingers.
        saved = self.model.opt.noslip_iterations
        if self.held is not None:
            self.model.opt.noslip_iterations = self.cfg.motion.carry_noslip_iterations
        try:
            return self._move(loc2)
        finally:
            self.model.opt.noslip_iterations = saved

    def _move(self, loc2: str):
        # a held object is carried slower: a glass held by its stem sits on its grasp like an
        # inverted pendulum, and the carry's accelerations tip it out of the fingers
        speed = self.cfg.motion.move_speed if self.held is None else self.cfg.motion.carry_speed
        held = self.held
        grip = None if held is None else self.object_xyz(held) - self.robot.ee_point()
        if self.held is not None:  # lift before carrying (docs/paper.md: 0.2 m)
            pos, _ = self.robot.site_pose()
            keep = self._hand_quat()
            self.move_to_pose(np.array([pos[0], pos[1], max(pos[2], self.cfg.motion.carry_lift)]), keep, speed=speed)
        pos, quat = self.location_pose(loc2)
        if quat is None:
            quat = self._reachable_carry_quat(pos)
        here = self.robot.site_pose()[0]
        if here[2] > pos[2] and not _same_rotation(quat, self._hand_quat(), self.cfg.motion.turn_tolerance_deg):
            # turn at the height the hand has, then go down: turning on the way down swung
            # the Gen3's fingers (from its home, hand level) into a wine glass below
            self.move_to_pose(np.array([pos[0], pos[1], here[2]]), quat, speed=speed)
        ok = self.move_to_pose(pos, quat, speed=speed)
        if not ok and held is not None and np.linalg.norm(
                self.object_xyz(held) - self.robot.ee_point() - grip) > self.cfg.place.drop_distance:
            self.held = None  # a stalled carry that threw the object: say so, as place does
            return False, "dropped during the carry"
        self.robot_at = loc2
        return ok, "" if ok else "target not reached (IK)"

    def _reachable_carry_quat(self, pos: np.ndarray) -> np.ndarray:
        """A carry keeps the hand's orientation; where the arm cannot reach ``pos`` so (a
        side-held object carried to a box beside the base: the Gen3's wrist at its limit), the
        hand turns about the vertical until its approach axis points away from the base, the
        way every arm reaches furthest. The held object stays upright either way."""
        keep = self._hand_quat()
        if self.robot.reach_error(pos, keep) < self.cfg.motion.reach_tolerance:
            return keep
        axis = self.robot.approach_axis()
        if np.hypot(axis[0], axis[1]) < 1e-6:  # pointing down: no heading to turn
            return keep
        yaw = np.arctan2(pos[1], pos[0]) - np.arctan2(axis[1], axis[0])
        return geo.quat_mul(geo.axis_angle_quat([0, 0, 1], yaw), keep)

    def _frame(self, target_xy, origin_xy=None) -> SkillFrame:
        """The skill frame yawed with the hand, its origin midway between the hand and
        ``target_xy`` (or at ``origin_xy``)."""
        ee = self.robot.ee_point()
        x_axis = geo.quat_to_mat(self.robot.train_frame_quat())[:, 0]
        yaw = float(np.arctan2(x_axis[1], x_axis[0]))
        return SkillFrame(0.5 * (ee[:2] + np.asarray(target_xy)) if origin_xy is None else origin_xy, yaw)

    def _run_policy(self, op: str, adapter: SkillAdapter, done, max_steps: int, hold_grip: bool = False):
        """Run operator ``op``'s policy until ``done`` decides or ``max_steps`` decisions pass."""
        policy = self.policies[op]
        policy.reset(adapter.observation(), adapter.target_pose())
        for _ in range(max_steps):
            action = policy(adapter.observation(), adapter.target_pose())
            if hold_grip:
                action = np.concatenate([action[:-1], [1.0]])
            adapter.apply(action)
            if self.on_step is not None:
                self.on_step(self)
            status = done(adapter)
            if status is not None:
                return status
        return False, "step limit"

    def run_grasp_skill(self, op: str, *, mode: str, obj: str, **_):
        """A learned skill of the grasp layout (``pickUp(mode, obj)``): grasp ``obj`` the
        ``mode`` way and lift it."""
        spec, trained = self.objects[obj], self.trained(op)
        z0 = self.object_xyz(obj)[2]
        # as in training, the hand starts clear above the object's top (spawn >= 0.15 m over
        # objects <= 0.14 m): a 0.2 m bottle would otherwise start between the fingers
        pos, _ = self.robot.site_pose()
        clear = z0 + spec.half_extents[2] + self.cfg.pick.approach_clearance
        quat = self._top_grasp_quat(obj) if mode == "top" else self._hand_quat()
        start = np.array([pos[0], pos[1], max(pos[2], clear)])
        if mode != "top" and self.cfg.pick.side_from_front > 0:
            start[:2], quat = self._side_pickup_start(obj, start[:2], quat)
        if pos[2] < clear or not _same_rotation(quat, self._hand_quat()) or np.linalg.norm(start - pos) > 1e-3:
            self.move_to_pose(start, quat)
        adapter = SkillAdapter(self.robot, self.model, self.data, layout="grasp", obj=obj, half_extents=spec.half_extents,
                               grasp_type="top" if mode == "top" else "side", frame=self._frame(self.object_xyz(obj)[:2]),
                               **self._skill_terms(trained))

        missed = [0]

        def done(a):
            if a.grasped() and lifted(self.object_xyz(obj)[2], z0, trained.task):  # success as in training
                return True, ""
            if self.object_xyz(obj)[2] < geo.OFF_TABLE_Z:
                return False, "object fell off the table"
            # the hand closed beside the object and stays closed on nothing: the policy has no
            # finger-width input to notice, and hovers until the step limit (traced on short
            # objects' side grasps), often knocking the object over; end early, so that a
            # replan can retry from the approach pose while the object still stands
            missed[0] = missed[0] + 1 if a.closing and not any(a.robot.pad_contacts(a.geoms)) else 0
            if self.cfg.pick.miss_patience and missed[0] >= self.cfg.pick.miss_patience:
                return False, "closed on nothing"
            return None

        ok, reason = self._run_policy(op, adapter, done, self.cfg.pick.steps)
        if ok:
            self.held = obj
        return ok, reason

    def _side_pickup_start(self, obj: str, xy: np.ndarray, quat: np.ndarray):
        """Where a side pickUp starts (xy, hand orientation): ``pick.side_from_front`` from the
        object, its yaw kept, on the side the hand is on (the plan's move brought it to the cell
        beside the object on the side it found free) where the arm reaches a level grasp at the
        object's centre from there; else on the side it reaches from; else toward the base
        (``_side_start``). The skill approaches from the side its hand starts on, along the axis
        across its closing axis; from one cell (4 cm) beside the object, 18 cm above it, it
        went round to the other side, into the obstacles the plan had kept it clear of (traced
        on the Panda's clear-and-place, 5 of 50 bottles)."""
        reached = [e < self.cfg.motion.reach_tolerance for e in self._level_side_errors(obj)]
        distance, centre = self.cfg.pick.side_from_front, self.object_xyz(obj)[:2]
        across = self._across_closing()
        if not any(reached):
            return self._side_start(obj, distance)
        # a start at centre - distance * across[i] approaches along across[i]: the hand's side is the i it lies behind
        behind = [float(-(xy - centre) @ a) if ok else -np.inf for a, ok in zip(across, reached)]
        return centre - distance * across[int(np.argmax(behind))], quat

    def _across_closing(self, body_quat: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The two horizontal directions across the hand's closing axis (the hand as it is, or
        with its ee_body at ``body_quat``): the ways a side grasp approaches."""
        closing = self._closing_axis(body_quat)[:2]
        across = np.array([-closing[1], closing[0]]) / max(np.linalg.norm(closing), 1e-9)
        return across, -across

    def _closing_axis(self, body_quat: np.ndarray | None = None) -> np.ndarray:
        if body_quat is None:
            return geo.quat_to_mat(self.robot.train_frame_quat())[:, 0]
        return self.robot.closing_axis_of(body_quat)

    def _level_side_errors(self, obj: str, body_quat: np.ndarray | None = None, start=None) -> list[float]:
        """The IK's error (on the robot alone, from the arm's joints or ``start``) at the
        object's centre with the hand (as it is, or at ``body_quat``) turned about its closing
        axis from pointing down to level, pointing each way of ``_across_closing``."""
        centre = self.object_xyz(obj)
        q = self._hand_quat() if body_quat is None else np.asarray(body_quat, float)
        closing = self._closing_axis(body_quat)
        errors = []
        for approach in self._across_closing(body_quat):
            for sign in (1.0, -1.0):
                turned = geo.quat_mul(geo.axis_angle_quat(closing, sign * np.pi / 2), q)
                if self.robot.approach_axis_of(turned)[:2] @ approach > 0.9:
                    errors.append(self.robot.reach_error(centre, turned, start=start))
                    break
            else:  # the hand does not point down: no level grasp by a turn about its closing axis
                errors.append(float("inf"))
        return errors

    def _side_start(self, obj: str, distance: float):
        """Where a side pickUp starts (``pick.side_from_front``): ``distance`` from the object
        toward the robot base, the hand turned about the vertical so that its closing axis
        lies across that line. The skill approaches from the side its hand starts on, along
        the axis across its closing axis (as the scripted operator it learned from), so the
        grasp comes through the front corridor the planner kept free, reaching away from the
        base; over the object the side was chance (traced on the Gen3: from the left, the
        wrist at its limit)."""
        centre = self.object_xyz(obj)[:2]
        radial = centre / max(np.linalg.norm(centre), 1e-9)
        closing = geo.quat_to_mat(self.robot.train_frame_quat())[:2, 0]
        across = np.array([-radial[1], radial[0]])
        yaw = np.arctan2(closing[0] * across[1] - closing[1] * across[0], closing @ across)
        yaw = (yaw + np.pi / 2) % np.pi - np.pi / 2  # either way along the line: the smaller turn
        return centre - distance * radial, geo.quat_mul(geo.axis_angle_quat([0, 0, 1], yaw), self._hand_quat())

    def _top_grasp_quat(self, obj: str) -> np.ndarray:
        """The hand turned about the vertical so that its open footprint clears the objects
        around ``obj`` (``grasp_yaw=clearance``); ``keep``: the current orientation."""
        q = self._hand_quat()
        if self.cfg.pick.grasp_yaw == "keep":
            return q
        if self.cfg.pick.grasp_yaw != "clearance":
            raise ValueError(f"runtime.pick.grasp_yaw={self.cfg.pick.grasp_yaw!r}: choose 'clearance' or 'keep'")
        centre = self.object_xyz(obj)
        neighbours = []
        for name, spec in self.objects.items():
            p = self.object_xyz(name)
            if name != obj and p[2] > 0.0:  # objects dropped off the table are gone
                neighbours.append((p[0] - centre[0], p[1] - centre[1], max(spec.half_extents[:2])))
        closing = geo.quat_to_mat(self.robot.train_frame_quat())[:2, 0]
        yaw = clear_grasp_yaw(closing, neighbours, *self.robot.hand_half_extents)
        return geo.quat_mul(geo.axis_angle_quat([0, 0, 1], yaw), q)

    def run_place_skill(self, op: str, *, obj: str, loc2: str, **_):
        """A learned skill of the place layout (``place(obj, loc1, loc2)``): set the held
        ``obj`` down upright at ``loc2``."""
        spec, trained = self.objects[obj], self.trained(op)
        task = trained.task
        zone = np.array([*self.locations[loc2], box_floor_height()])
        adapter = SkillAdapter(self.robot, self.model, self.data, layout="place", obj=obj, half_extents=spec.half_extents,
                               zone_world=zone, frame=self._frame(zone[:2]),
                               **self._skill_terms(trained))
        count, lost = [0], [0]
        grip_offset = self.object_xyz(obj) - self.robot.ee_point()

        def left_hand() -> bool:
            """G can drop while the object still moves with the hand (one pad touching)."""
            offset = self.object_xyz(obj) - self.robot.ee_point()
            return bool(np.linalg.norm(offset - grip_offset) > self.cfg.place.drop_distance)

        def done(a):
            d = base_centre(a.corners()) - a.zone
            axis = geo.quat_to_mat(a.object_state()[1])[:, 2]
            inside = self._in_place_region(obj, d, task.zone_radius) and set_down(d, axis, task)
            count[0] = count[0] + 1 if inside else 0
            if count[0] >= task.n_place:
                return True, ""
            lost[0] = 0 if (a.grasped() or inside) else lost[0] + 1
            # as in training, G lost for a few decisions; and the object has left the hand
            if lost[0] >= trained.env.grasp_signal.release_patience and left_hand():
                return False, "dropped"
            return None

        # a skill trained with task.hold_grip keeps the hand closed as in its training world (the
        # plan's release opens it)
        ok, reason = self._run_policy(op, adapter, done, self.cfg.place.steps, hold_grip=trained.task.hold_grip)
        self.robot_at = loc2 if ok else self.robot_at
        if reason == "dropped":  # out of the hand: a replan reads where it lies
            self.held = None
        return ok, reason

    def run_push_skill(self, op: str, *, obj: str, loc2: str, **_):
        """A learned skill of the push layout (``push(obj, loc1, loc2)``): slide ``obj`` with
        the hand closed until its base centre has stayed within the skill's zone radius of
        ``loc2``'s centre, upright, for its n_push decisions, as in training; then lift the
        hand straight up to the approach height and open it."""
        spec, trained = self.objects[obj], self.trained(op)
        task = trained.task
        zone = np.array([*self.locations[loc2], 0.0])
        self._grip(True)  # the skill trained with the hand closed from the start
        # the skill frame's origin midway between object and zone: both lie in its training area
        frame = self._frame(zone[:2], origin_xy=0.5 * (self.object_xyz(obj)[:2] + zone[:2]))
        adapter = SkillAdapter(self.robot, self.model, self.data, layout="push", obj=obj, half_extents=spec.half_extents,
                               zone_world=zone, frame=frame, **self._skill_terms(trained))
        count = [0]

        def done(a):
            corners = a.corners()
            axis = geo.quat_to_mat(a.object_state()[1])[:, 2]
            tilt = np.rad2deg(geo.tilt_from(axis, UP))
            inside = tilt <= task.upright_max_deg and within_zone(base_centre(corners) - a.zone, task.zone_radius)
            count[0] = count[0] + 1 if inside else 0
            if count[0] >= task.n_push:
                return True, ""
            if tilt > task.push_tip_deg:
                return False, "tipped over"
            if self.object_xyz(obj)[2] < geo.OFF_TABLE_Z:
                return False, "object fell off the table"
            if corners[:, 2].min() > task.push_lift_limit:
                return False, "lifted"
            return None

        ok, reason = self._run_policy(op, adapter, done, int(task.max_steps), hold_grip=bool(task.hold_grip))
        pos, _ = self.robot.site_pose()
        self.move_to_pose(np.array([pos[0], pos[1], max(pos[2], self.cfg.motion.approach_height)]), self._hand_quat())
        self._grip(False)
        self.robot_at = loc2 if ok else self.robot_at
        return ok, reason

    def _in_place_region(self, obj: str, base_to_zone: np.ndarray, zone_radius: float) -> bool:
        """``place.region=zone``: the base centre within the skill's ``zone_radius`` of the zone
        centre, as in training; ``box``: the object wholly inside the box's floor area, which is what the
        operator's effect ``(at ?o box)`` asks for."""
        if self.cfg.place.region == "zone":
            return within_zone(base_to_zone, zone_radius)
        if self.cfg.place.region != "box":
            raise ValueError(f"runtime.place.region={self.cfg.place.region!r}: choose 'box' or 'zone'")
        room = np.asarray(BOX_INNER) - max(self.objects[obj].half_extents[:2])
        return bool(np.all(np.abs(self.object_xyz(obj)[:2] - np.asarray(self.box_xy)) <= room))

    def open_gripper(self, obj: str):
        """The ``release`` primitive: open, then back the hand out along its approach axis
        (straight up for a top grasp; lifting straight up out of a side grasp of a glass's stem
        catches the bowl) at ``release.retreat_speed``. Fails if the object rose with the hand
        above where it was held (read before the hand opens: an obstacle let go over the
        disposal point has reached the floor by then, and settling there it once counted as a
        rise)."""
        z0 = self.object_xyz(obj)[2]
        self._grip(False)
        self.held = None
        pos, _ = self.robot.site_pose()
        keep = self._hand_quat()
        approach = -geo.quat_to_mat(self.robot.train_frame_quat())[:, 2]
        rel = self.cfg.release
        self.move_to_pose(pos - rel.retreat_distance * approach, keep, speed=rel.retreat_speed,
                          max_decisions=int(np.ceil(rel.retreat_distance / rel.retreat_speed)) + 20)
        if self.object_xyz(obj)[2] - z0 > self.cfg.release.rise_limit:
            return False, "object rose with the hand"
        return True, ""

    # ---- plans -----------------------------------------------------------------------
    def check_effects(self, domain, step: tuple, observed: set) -> list[str]:
        """Observable effects (holding, at of items) that the operator promised but the scene lacks."""
        op = domain.operators.get(step[0])
        if op is None:
            return []
        binding = dict(zip((v for v, _ in op.parameters), step[1:]))
        missing = []
        for atom in op.add:
            fact = substitute(atom, binding)
            if fact[0] == "holding" or (fact[0] == "at" and fact[1] != "robot" and not any(t.startswith("?") for t in fact)):
                if fact not in observed:
                    missing.append(format_atom(fact))
        for atom in op.delete:
            fact = substitute(atom, binding)
            if fact[0] == "holding" and fact in observed:
                missing.append("not " + format_atom(fact))
        return missing

    def execute(self, domain, tasks: list, planner: Planner | None = None) -> EpisodeResult:
        self.domain = domain
        planner = planner or Planner(domain)
        retries = self.cfg.plans.max_replans if self.cfg.plans.replan else 0
        result = None
        for attempt in range(retries + 1):
            ab = self.sense()
            try:
                plan = planner.plan(Problem(dict(ab.objects), restrict(ab, domain.predicates), tasks)).plan
            except (NoPlan, PlanningError) as err:
                if result is None:
                    result = EpisodeResult([], failed_operator=f"planning: {err}")
                break
            if result is None:
                result = EpisodeResult([format_atom(s) for s in plan])
            result.replans = attempt
            failed = False
            for step in plan:
                outcome = self.run_operator(step)
                observed = restrict(self.sense(), domain.predicates)
                missing = self.check_effects(domain, step, observed)
                if missing and outcome.success:
                    outcome.success, outcome.reason = False, f"effects missing: {', '.join(missing)}"
                result.outcomes.append(outcome)
                if not outcome.success:
                    result.failed_operator = outcome.step
                    failed = True
                    break
            if not failed:
                result.success = True
                result.failed_operator = ""
                break
        return result


LEARNED_RUNNERS = {"grasp": "run_grasp_skill", "place": "run_place_skill", "push": "run_push_skill"}  # layout -> runner


def _rotation_deg(q0, q1) -> float:
    """Angle of the rotation between two unit quaternions."""
    return float(np.rad2deg(geo.quat_angle(geo.quat_mul(geo.quat_conj(np.asarray(q0)), np.asarray(q1)))))


def _same_rotation(q0, q1, tol_deg: float = 0.5) -> bool:
    return _rotation_deg(q0, q1) <= tol_deg


def _min_jerk(t: float) -> float:
    """Minimum-jerk time scaling: zero velocity and acceleration at both ends, so a held
    object is not swung out of the grasp when a move starts or stops."""
    return t**3 * (10 - 15 * t + 6 * t**2)


def _slerp(q0, q1, a: float) -> np.ndarray:
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    if np.dot(q0, q1) < 0:
        q1 = -q1
    out = np.empty(4)
    d = np.clip(np.dot(q0, q1), -1.0, 1.0)
    theta = np.arccos(d)
    if theta < 1e-6:
        return q1
    out[:] = (np.sin((1 - a) * theta) * q0 + np.sin(a * theta) * q1) / np.sin(theta)
    return out / np.linalg.norm(out)
