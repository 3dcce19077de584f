"""Atoms, literals and the text syntax the domain and skill YAML files use.

An atom is a tuple ``(predicate, arg, ...)``; an argument starting with ``?`` is a variable.
Text forms: ``at(robot, ?l)``, ``not holding(?o)``, ``?mode = lat``, ``?a != ?b``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

Atom = tuple[str, ...]
_ATOM = re.compile(r"^\s*([A-Za-z_][\w-]*)\s*\(\s*(.*?)\s*\)\s*$")
_NAME = re.compile(r"^\??[A-Za-z_][\w-]*$")


class SyntaxProblem(ValueError):
    pass


def is_var(term: str) -> bool:
    return term.startswith("?")


def parse_atom(text: str) -> Atom:
    m = _ATOM.match(text)
    if not m:
        raise SyntaxProblem(f"{text!r} is not of the form name(arg, ...)")
    args = [a.strip() for a in m.group(2).split(",")] if m.group(2) else []
    for a in args:
        if not _NAME.match(a):
            raise SyntaxProblem(f"{text!r}: bad argument {a!r}")
    return (m.group(1), *args)


def format_atom(atom: Atom) -> str:
    return f"{atom[0]}({', '.join(atom[1:])})"


@dataclass(frozen=True)
class Literal:
    """A positive or negative atom, or an (in)equality ``('=', a, b)``."""

    atom: Atom
    positive: bool = True

    @property
    def is_equality(self) -> bool:
        return self.atom[0] == "="

    def variables(self) -> set[str]:
        return {t for t in self.atom[1:] if is_var(t)}

    def __str__(self) -> str:
        if self.is_equality:
            return f"{self.atom[1]} {'=' if self.positive else '!='} {self.atom[2]}"
        return ("" if self.positive else "not ") + format_atom(self.atom)


def parse_literal(text: str) -> Literal:
    text = text.strip()
    for op, positive in (("!=", False), ("=", True)):
        if op in text:
            left, right = (s.strip() for s in text.split(op, 1))
            if not (_NAME.match(left) and _NAME.match(right)):
                raise SyntaxProblem(f"{text!r}: bad (in)equality")
            return Literal(("=", left, right), positive)
    if text.startswith("not "):
        return Literal(parse_atom(text[4:]), positive=False)
    return Literal(parse_atom(text))


def substitute(atom: Atom, binding: dict[str, str]) -> Atom:
    return tuple(binding.get(t, t) if is_var(t) else t for t in atom)


def match(pattern: Atom, fact: Atom, binding: dict[str, str]) -> dict[str, str] | None:
    """Extend ``binding`` so that ``pattern`` equals ``fact``, or None."""
    if len(pattern) != len(fact):
        return None
    out = binding
    for p, f in zip(pattern[1:], fact[1:]):
        if is_var(p):
            bound = out.get(p)
            if bound is None:
                if out is binding:
                    out = dict(binding)
                out[p] = f
            elif bound != f:
                return None
        elif p != f:
            return None
    return out
