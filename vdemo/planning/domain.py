"""HTN planning domain: types, constants, predicates, operators, compound tasks, methods.

Parsed from plain dicts (a Hydra-composed ``conf/domain/*.yaml`` and the skill specs of the
repository), validated once, so the planner can trust it. Every problem is reported as
``DomainError`` naming the file, the field and what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vdemo.planning.logic import (
    Atom,
    Literal,
    SyntaxProblem,
    format_atom,
    is_var,
    parse_atom,
    parse_literal,
)


class DomainError(ValueError):
    def __init__(self, source: str, where: str, problem: str):
        super().__init__(f"{source}: {where}: {problem}")
        self.source, self.where, self.problem = source, where, problem


@dataclass(frozen=True)
class Operator:
    name: str
    parameters: tuple[tuple[str, str], ...]  # (?var, type), the operator's signature
    variables: tuple[tuple[str, str], ...]  # further (?var, type) bound by the preconditions
    precondition: tuple[Literal, ...]
    prec_op: tuple[Literal, ...]  # operator-specific preconditions of a learned skill
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    source: str = ""

    @property
    def all_preconditions(self) -> tuple[Literal, ...]:
        return self.precondition + self.prec_op

    @property
    def typed_vars(self) -> dict[str, str]:
        return dict(self.parameters + self.variables)


@dataclass(frozen=True)
class Method:
    name: str
    task: Atom
    parameters: tuple[tuple[str, str], ...]
    precondition: tuple[Literal, ...]
    subtasks: tuple[Atom, ...]
    source: str = ""

    @property
    def typed_vars(self) -> dict[str, str]:
        return dict(self.parameters)


@dataclass
class Domain:
    name: str
    types: dict[str, str | None]
    constants: dict[str, str]
    predicates: dict[str, tuple[str, ...]]
    tasks: dict[str, tuple[tuple[str, str], ...]]
    operators: dict[str, Operator] = field(default_factory=dict)
    methods: list[Method] = field(default_factory=list)
    source: str = ""
    symbolic: frozenset = frozenset()  # operators of the domain file: bookkeeping, no motion

    def is_subtype(self, t: str, parent: str) -> bool:
        while t is not None:
            if t == parent:
                return True
            t = self.types.get(t)
        return False

    def methods_for(self, task: str) -> list[Method]:
        return [m for m in self.methods if m.task[0] == task]

    def static_predicates(self) -> set[str]:
        """Predicates no operator changes: indexed once per problem by the planner."""
        changed = {a[0] for op in self.operators.values() for a in op.add + op.delete}
        return set(self.predicates) - changed


# ---- parsing --------------------------------------------------------------------------
def _typed(source: str, where: str, spec, domain_types) -> tuple[tuple[str, str], ...]:
    if spec is None:
        return ()
    if not isinstance(spec, dict):
        raise DomainError(source, where, f"expected a mapping name: type, got {type(spec).__name__}")
    out = []
    for name, typ in spec.items():
        if typ not in domain_types:
            raise DomainError(source, f"{where}.{name}", f"unknown type {typ!r}")
        out.append((f"?{name}", typ))
    return tuple(out)


def _list(source: str, where: str, value) -> list:
    if value is None:
        return []
    if not isinstance(value, (list, tuple)):
        raise DomainError(source, where, f"expected a list, got {type(value).__name__}")
    return list(value)


def _parse(source: str, where: str, text, parser):
    if not isinstance(text, str):
        raise DomainError(source, where, f"expected text, got {text!r}")
    try:
        return parser(text)
    except SyntaxProblem as err:
        raise DomainError(source, where, str(err)) from None


def parse_operator(name: str, spec: dict, source: str, types) -> Operator:
    where = f"operators.{name}"
    if not isinstance(spec, dict):
        raise DomainError(source, where, "expected a mapping")
    known = {"parameters", "variables", "precondition", "prec_op", "add", "delete"}
    unknown = set(spec) - known
    if unknown:
        raise DomainError(source, where, f"unknown field(s) {sorted(unknown)}; allowed: {sorted(known)}")
    lits = lambda key: tuple(_parse(source, f"{where}.{key}", t, parse_literal) for t in _list(source, f"{where}.{key}", spec.get(key)))
    atoms = lambda key: tuple(_parse(source, f"{where}.{key}", t, parse_atom) for t in _list(source, f"{where}.{key}", spec.get(key)))
    return Operator(
        name=name,
        parameters=_typed(source, f"{where}.parameters", spec.get("parameters"), types),
        variables=_typed(source, f"{where}.variables", spec.get("variables"), types),
        precondition=lits("precondition"), prec_op=lits("prec_op"),
        add=atoms("add"), delete=atoms("delete"), source=source,
    )


def parse_method(name: str, spec: dict, source: str, types) -> Method:
    where = f"methods.{name}"
    if not isinstance(spec, dict) or "task" not in spec:
        raise DomainError(source, where, "expected a mapping with a 'task' field")
    known = {"task", "parameters", "precondition", "subtasks"}
    unknown = set(spec) - known
    if unknown:
        raise DomainError(source, where, f"unknown field(s) {sorted(unknown)}; allowed: {sorted(known)}")
    return Method(
        name=name,
        task=_parse(source, f"{where}.task", spec["task"], parse_atom),
        parameters=_typed(source, f"{where}.parameters", spec.get("parameters"), types),
        precondition=tuple(_parse(source, f"{where}.precondition", t, parse_literal)
                           for t in _list(source, f"{where}.precondition", spec.get("precondition"))),
        subtasks=tuple(_parse(source, f"{where}.subtasks", t, parse_atom)
                       for t in _list(source, f"{where}.subtasks", spec.get("subtasks"))),
        source=source,
    )


def parse_domain(data: dict, source: str, operators: list[Operator] = ()) -> Domain:
    """A validated ``Domain`` from a domain dict plus operators from the skill repository."""
    if not isinstance(data, dict):
        raise DomainError(source, "<top>", "a domain file must be a mapping")
    known = {"name", "types", "constants", "predicates", "tasks", "operators", "methods"}
    unknown = set(data) - known
    if unknown:
        raise DomainError(source, "<top>", f"unknown field(s) {sorted(unknown)}; allowed: {sorted(known)}")
    types = dict(data.get("types") or {})
    for t, parent in types.items():
        if parent is not None and parent not in types:
            raise DomainError(source, f"types.{t}", f"unknown parent type {parent!r}")
    constants = dict(data.get("constants") or {})
    for c, t in constants.items():
        if t not in types:
            raise DomainError(source, f"constants.{c}", f"unknown type {t!r}")
    predicates = {}
    for p, args in (data.get("predicates") or {}).items():
        for t in _list(source, f"predicates.{p}", args):
            if t not in types:
                raise DomainError(source, f"predicates.{p}", f"unknown type {t!r}")
        predicates[p] = tuple(args)
    tasks = {t: _typed(source, f"tasks.{t}", spec, types) for t, spec in (data.get("tasks") or {}).items()}
    domain = Domain(str(data.get("name", "domain")), types, constants, predicates, tasks, source=source)
    for op in [*operators, *(parse_operator(n, s, source, types) for n, s in (data.get("operators") or {}).items())]:
        if op.name in domain.operators:
            raise DomainError(op.source, f"operators.{op.name}", f"operator defined twice (also in {domain.operators[op.name].source})")
        if op.name in tasks:
            raise DomainError(op.source, f"operators.{op.name}", "name is also a compound task")
        domain.operators[op.name] = op
    domain.symbolic = frozenset(data.get("operators") or {})
    domain.methods = [parse_method(n, s, source, types) for n, s in (data.get("methods") or {}).items()]
    validate_domain(domain)
    return domain


# ---- validation -----------------------------------------------------------------------
def _check_atom(domain: Domain, source: str, where: str, atom: Atom, typed: dict[str, str], signature=None):
    name, args = atom[0], atom[1:]
    arg_types = signature if signature is not None else domain.predicates.get(name)
    if arg_types is None:
        raise DomainError(source, where, f"unknown predicate {name!r} in {format_atom(atom)}")
    if len(args) != len(arg_types):
        raise DomainError(source, where, f"wrong arity in {format_atom(atom)}: {name} takes {len(arg_types)} argument(s)")
    for a, t in zip(args, arg_types):
        have = typed.get(a) if is_var(a) else domain.constants.get(a)
        if have is None:
            what = "unbound variable" if is_var(a) else "unknown constant"
            raise DomainError(source, where, f"{what} {a!r} in {format_atom(atom)}")
        if not (domain.is_subtype(have, t) or domain.is_subtype(t, have)):
            raise DomainError(source, where, f"{a!r} has type {have!r}, {name} expects {t!r} in {format_atom(atom)}")


def _check_literals(domain, source, where, literals, typed):
    for lit in literals:
        if lit.is_equality:
            for a in lit.atom[1:]:
                if (is_var(a) and a not in typed) or (not is_var(a) and a not in domain.constants):
                    raise DomainError(source, where, f"unbound variable or unknown constant {a!r} in {lit}")
        else:
            _check_atom(domain, source, where, lit.atom, typed)


def validate_domain(domain: Domain) -> None:
    for op in domain.operators.values():
        where, typed = f"operators.{op.name}", op.typed_vars
        _check_literals(domain, op.source, f"{where}.precondition", op.precondition, typed)
        _check_literals(domain, op.source, f"{where}.prec_op", op.prec_op, typed)
        for key, atoms in (("add", op.add), ("delete", op.delete)):
            for a in atoms:
                _check_atom(domain, op.source, f"{where}.{key}", a, typed)
    for m in domain.methods:
        where, typed = f"methods.{m.name}", m.typed_vars
        if m.task[0] not in domain.tasks:
            raise DomainError(m.source, f"{where}.task", f"{m.task[0]!r} is not a declared compound task")
        _check_atom(domain, m.source, f"{where}.task", m.task, typed, [t for _, t in domain.tasks[m.task[0]]])
        _check_literals(domain, m.source, f"{where}.precondition", m.precondition, typed)
        for sub in m.subtasks:
            if sub[0] in domain.operators:
                signature = [t for _, t in domain.operators[sub[0]].parameters]
            elif sub[0] in domain.tasks:
                signature = [t for _, t in domain.tasks[sub[0]]]
            else:
                raise DomainError(m.source, f"{where}.subtasks", f"{sub[0]!r} is neither an operator nor a compound task")
            _check_atom(domain, m.source, f"{where}.subtasks", sub, typed, signature)
    for task in domain.tasks:
        if not domain.methods_for(task):
            raise DomainError(domain.source, f"tasks.{task}", "compound task has no method")
