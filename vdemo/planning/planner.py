"""Total-order forward-decomposition HTN planner (SHOP-style).

Written here because ``gtpyhop`` has no unification and does not backtrack over bindings.
The planner takes the first task of the agenda: an operator is applied for every binding of
its preconditions (prec_op included) that the state allows; a compound task is replaced by
the subtasks of each applicable method, in the domain's order. Variables not bound by a
positive literal range over the problem's objects of their type. Choices are explored depth
first with backtracking; the decomposition depth and the number of expansions are bounded.
The result carries the plan and the decomposition tree; failure carries the deepest point
reached and why it could not go on.
"""

from __future__ import annotations

import itertools
import time
from collections import defaultdict
from dataclasses import dataclass, field

from vdemo.planning.domain import Domain
from vdemo.planning.logic import Atom, Literal, format_atom, is_var, match, substitute


class PlanningError(RuntimeError):
    pass


class NoPlan(PlanningError):
    pass


class PlanningLimit(PlanningError):
    pass


@dataclass
class TreeNode:
    label: str  # "task  [method]" or the ground operator
    children: list[TreeNode] = field(default_factory=list)

    def render(self, indent: str = "") -> str:
        lines = [indent + self.label]
        for c in self.children:
            lines.append(c.render(indent + "  "))
        return "\n".join(lines)


@dataclass
class PlanResult:
    plan: list[Atom]
    tree: TreeNode
    expansions: int
    seconds: float

    def steps(self) -> list[str]:
        return [format_atom(a) for a in self.plan]


@dataclass
class Problem:
    objects: dict[str, str]  # name -> type (domain constants are added automatically)
    state: set[Atom]
    tasks: list[Atom]


class _State:
    """Static facts as sets (first-argument indexes built on first use); fluent facts
    copied on write (they are few)."""

    def __init__(self, static: dict[str, set], fluent: frozenset, index: dict | None = None):
        self.static, self.fluent = static, fluent
        self._index = index if index is not None else {}

    def derive(self, fluent: frozenset) -> _State:
        return _State(self.static, fluent, self._index)

    def candidates(self, pattern: Atom, binding: dict) -> list[Atom]:
        grounded = substitute(pattern, binding)
        if not any(is_var(t) for t in grounded[1:]):
            return [grounded] if self.holds(grounded) else []
        if pattern[0] not in self.static:
            return sorted(f for f in self.fluent if f[0] == pattern[0])
        first = grounded[1] if len(grounded) > 1 and not is_var(grounded[1]) else None
        index = self._index.get(pattern[0])
        if index is None:
            index = self._index[pattern[0]] = defaultdict(list)
            for fact in sorted(self.static[pattern[0]]):
                index[None].append(fact)
                if len(fact) > 1:
                    index[fact[1]].append(fact)
        return index.get(first, [])

    def holds(self, atom: Atom) -> bool:
        facts = self.static.get(atom[0])
        return atom in (facts if facts is not None else self.fluent)


class Planner:
    def __init__(self, domain: Domain, max_depth: int = 500, max_expansions: int = 200_000):
        self.domain, self.max_depth, self.max_expansions = domain, max_depth, max_expansions
        self._static = domain.static_predicates()

    # ---- bindings ----------------------------------------------------------------------
    def _satisfy(self, literals, state: _State, binding: dict, typed: dict, objects_by_type, failures):
        """All extensions of ``binding`` under which every literal holds."""
        pending = list(literals)
        if not pending:
            unbound = [v for v in typed if v not in binding]
            if unbound:
                yield from self._enumerate(unbound, binding, typed, objects_by_type)
            else:
                yield binding
            return
        # most-bound positive literal first; negations and (in)equalities once ground
        def score(lit: Literal):
            ground = all(not is_var(t) or t in binding for t in lit.atom[1:])
            if lit.is_equality or not lit.positive:
                return (0, 0) if ground else (2, 0)
            return (1, -sum(1 for t in lit.atom[1:] if not is_var(t) or t in binding))

        pending.sort(key=score)
        lit, rest = pending[0], pending[1:]
        ground = all(not is_var(t) or t in binding for t in lit.atom[1:])
        if not ground and (lit.is_equality or not lit.positive):
            # variables only in negations/inequalities: range over their type
            free = [t for t in lit.atom[1:] if is_var(t) and t not in binding]
            for b in self._enumerate(free, binding, typed, objects_by_type):
                yield from self._satisfy(literals, state, b, typed, objects_by_type, failures)
            return
        if lit.is_equality:
            a, b = (binding.get(t, t) for t in lit.atom[1:])
            if (a == b) == lit.positive:
                yield from self._satisfy(rest, state, binding, typed, objects_by_type, failures)
            else:
                failures.append((lit, binding))
            return
        if not lit.positive:
            if not state.holds(substitute(lit.atom, binding)):
                yield from self._satisfy(rest, state, binding, typed, objects_by_type, failures)
            else:
                failures.append((lit, binding))
            return
        found = False
        for fact in state.candidates(lit.atom, binding):
            b = match(lit.atom, fact, binding)
            if b is not None and self._types_ok(b, typed):
                found = True
                yield from self._satisfy(rest, state, b, typed, objects_by_type, failures)
        if not found:
            failures.append((lit, binding))

    def _types_ok(self, binding, typed) -> bool:
        for var, value in binding.items():
            want = typed.get(var)
            have = self._object_types.get(value)
            if want is not None and (have is None or not self.domain.is_subtype(have, want)):
                return False
        return True

    def _enumerate(self, variables, binding, typed, objects_by_type):
        if not variables:
            yield binding
            return
        var, rest = variables[0], variables[1:]
        for obj in objects_by_type(typed[var]):
            b = dict(binding)
            b[var] = obj
            yield from self._enumerate(rest, b, typed, objects_by_type)

    # ---- search ------------------------------------------------------------------------
    def plan(self, problem: Problem) -> PlanResult:
        t0 = time.perf_counter()
        self._ids = itertools.count(1)
        self._object_types = {**self.domain.constants, **problem.objects}
        for name, typ in problem.objects.items():
            if typ not in self.domain.types:
                raise PlanningError(f"object {name!r} has unknown type {typ!r}")
        by_type_cache: dict[str, list[str]] = {}

        def objects_by_type(t):
            if t not in by_type_cache:
                by_type_cache[t] = sorted(o for o, ot in self._object_types.items() if self.domain.is_subtype(ot, t))
            return by_type_cache[t]

        static = {p: set() for p in self._static}
        fluent = set()
        for fact in problem.state:
            table = static.get(fact[0])
            if table is not None:
                table.add(fact)
            elif fact[0] in self.domain.predicates:
                fluent.add(fact)
            else:
                raise PlanningError(f"state fact {format_atom(fact)} uses unknown predicate {fact[0]!r}")
        for task in problem.tasks:
            if task[0] not in self.domain.tasks and task[0] not in self.domain.operators:
                raise PlanningError(f"unknown task {format_atom(task)}")
        root = _State(static, frozenset(fluent))

        deepest = {"progress": -1, "why": "no task to plan"}
        expansions = 0
        # each agenda entry: (task atom, depth, parent tree id); tree edges kept per path
        start = (root, tuple((t, 1, 0) for t in problem.tasks), (), ())
        stack = [iter([start])]
        while stack:
            try:
                state, agenda, plan, edges = next(stack[-1])
            except StopIteration:
                stack.pop()
                continue
            if not agenda:
                return PlanResult(list(_unroll(plan)), _tree(edges, problem.tasks), expansions,
                                  time.perf_counter() - t0)
            expansions += 1
            if expansions > self.max_expansions:
                raise PlanningLimit(f"expansion bound {self.max_expansions} exceeded "
                                    f"(at {format_atom(agenda[0][0])}); raise planner.max_expansions")
            if agenda[0][1] > self.max_depth:
                raise PlanningLimit(f"decomposition depth {self.max_depth} exceeded at "
                                    f"{format_atom(agenda[0][0])}: a recursive method makes no progress?")
            stack.append(self._expand(state, agenda, plan, edges, objects_by_type, deepest))
        raise NoPlan(f"no plan: deepest failure after {deepest['progress']} step(s): {deepest['why']}")

    def _expand(self, state, agenda, plan, edges, objects_by_type, deepest):
        (task, depth, parent), rest = agenda[0], agenda[1:]
        failures: list = []
        produced = False
        if task[0] in self.domain.operators:
            op = self.domain.operators[task[0]]
            binding = dict(zip((v for v, _ in op.parameters), task[1:]))
            if len(task) - 1 != len(op.parameters) or not self._types_ok(binding, op.typed_vars):
                failures.append((None, f"{format_atom(task)} does not fit {op.name}'s signature"))
            else:
                for b in self._satisfy(op.all_preconditions, state, binding, op.typed_vars, objects_by_type, failures):
                    delete = {substitute(a, b) for a in op.delete}
                    add = {substitute(a, b) for a in op.add}
                    new = state.derive((state.fluent - delete) | add)
                    ground = substitute((op.name, *(v for v, _ in op.parameters)), b)
                    produced = True
                    yield new, rest, (ground, plan), ((parent, format_atom(ground), next(self._ids)), edges)
        else:
            for m in self.domain.methods_for(task[0]):
                binding = match(m.task, task, {})
                if binding is None or not self._types_ok(binding, m.typed_vars):
                    continue
                for b in self._satisfy(m.precondition, state, binding, m.typed_vars, objects_by_type, failures):
                    node_id = next(self._ids)
                    subs = tuple((substitute(s, b), depth + 1, node_id) for s in m.subtasks)
                    produced = True
                    yield state, subs + rest, plan, ((parent, f"{format_atom(task)}  [{m.name}]", node_id), edges)
        if not produced:
            progress = _length(plan)
            if progress >= deepest["progress"]:
                deepest["progress"] = progress
                deepest["why"] = _explain(task, failures, self.domain)


def _length(linked) -> int:
    n = 0
    while linked:
        n, linked = n + 1, linked[1]
    return n


def _unroll(linked):
    items = []
    while linked:
        items.append(linked[0])
        linked = linked[1]
    return reversed(items)


def _tree(edges, tasks) -> TreeNode:
    root = TreeNode("plan")
    nodes = {0: root}
    for parent, label, node_id in _unroll(edges):
        node = TreeNode(label)
        nodes[node_id] = node
        nodes[parent].children.append(node)
    return root


def _explain(task: Atom, failures, domain: Domain) -> str:
    if task[0] not in domain.operators and not domain.methods_for(task[0]):
        return f"{format_atom(task)}: no method"
    if not failures:
        return f"{format_atom(task)}: no method matches its arguments"
    lit, binding = failures[-1]
    if lit is None:
        return binding
    shown = substitute(lit.atom, binding) if not lit.is_equality else lit.atom
    text = str(Literal(shown, lit.positive)) if not lit.is_equality else str(lit)
    return f"{format_atom(task)}: precondition {text} does not hold"
