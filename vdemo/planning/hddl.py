"""Export a domain and a problem to total-order HDDL.

The mapping is one to one: types, constants, predicates, compound tasks, methods (with
``:ordered-subtasks``) and actions keep their names. The only rewrite: an operator's
``variables`` (bound by its preconditions) become extra HDDL action parameters, so each
method passes fresh method parameters for them in its subtasks.
"""

from __future__ import annotations

from vdemo.planning.domain import Domain
from vdemo.planning.logic import Atom, Literal
from vdemo.planning.planner import Problem


def _atom(atom: Atom) -> str:
    return "(" + " ".join(atom) + ")"


def _literal(lit: Literal) -> str:
    inner = f"(= {lit.atom[1]} {lit.atom[2]})" if lit.is_equality else _atom(lit.atom)
    return inner if lit.positive else f"(not {inner})"


def _and(items: list[str]) -> str:
    return "(and " + " ".join(items) + ")" if items else "()"


def _params(typed) -> str:
    return " ".join(f"{v} - {t}" for v, t in typed)


def _types(domain: Domain) -> str:
    lines = []
    for t, parent in domain.types.items():
        lines.append(f"{t} - {parent or 'object'}")
    return "\n    ".join(lines)


def domain_to_hddl(domain: Domain) -> str:
    out = [f"(define (domain {domain.name})",
           "  (:requirements :hierarchy :typing :negative-preconditions :equality :method-preconditions)",
           f"  (:types\n    {_types(domain)})"]
    if domain.constants:
        out.append("  (:constants " + " ".join(f"{c} - {t}" for c, t in domain.constants.items()) + ")")
    out.append("  (:predicates\n    " + "\n    ".join(
        "(" + " ".join([p] + [f"?a{i} - {t}" for i, t in enumerate(args)]) + ")" for p, args in domain.predicates.items()
    ) + ")")
    for task, params in domain.tasks.items():
        out.append(f"  (:task {task} :parameters ({_params(params)}))")
    for m in domain.methods:
        params = list(m.parameters)
        subtasks = []
        for i, sub in enumerate(m.subtasks):
            args = list(sub[1:])
            op = domain.operators.get(sub[0])
            if op is not None:
                for var, typ in op.variables:
                    fresh = f"?{sub[0]}{i}_{var[1:]}"
                    params.append((fresh, typ))
                    args.append(fresh)
            subtasks.append(f"(t{i} {_atom((sub[0], *args))})")
        out.append(
            f"  (:method {m.name}\n    :parameters ({_params(params)})\n    :task {_atom(m.task)}\n"
            f"    :precondition {_and([_literal(lit) for lit in m.precondition])}\n"
            f"    :ordered-subtasks {_and(subtasks)})"
        )
    for op in domain.operators.values():
        effects = [_atom(a) for a in op.add] + [f"(not {_atom(a)})" for a in op.delete]
        out.append(
            f"  (:action {op.name}\n    :parameters ({_params(op.parameters + op.variables)})\n"
            f"    :precondition {_and([_literal(lit) for lit in op.all_preconditions])}\n"
            f"    :effect {_and(effects)})"
        )
    out.append(")")
    return "\n".join(out) + "\n"


def problem_to_hddl(domain: Domain, problem: Problem, name: str = "problem") -> str:
    objects = " ".join(f"{o} - {t}" for o, t in sorted(problem.objects.items()) if o not in domain.constants)
    tasks = " ".join(f"(t{i} {_atom(t)})" for i, t in enumerate(problem.tasks))
    init = "\n    ".join(_atom(f) for f in sorted(problem.state))
    return (
        f"(define (problem {name}) (:domain {domain.name})\n"
        f"  (:objects {objects})\n"
        f"  (:htn :parameters () :ordered-subtasks (and {tasks}))\n"
        f"  (:init\n    {init}))\n"
    )
