"""Learnable parameters: which clauses have them, their start, and the learnt text.

A parameter belongs to one *clause* written with a ``t(...)`` probability,
and every ground instance of that clause shares it, as in ProbLog:
``t(_)::squeaks(H) :- hinge(H).`` has one parameter however many hinges
there are.  Each head of an annotated disjunction is a clause of its own with
its own parameter; the learnable heads of one disjunction always sum to what
its fixed heads leave (1 if all are learnable), so a learnt disjunction has
no implicit "none of them" outcome.

``t(p)`` starts at ``p``; ``t(_)`` starts at a draw from ``seed``.  Start
values of a disjunction's learnable heads are scaled to that sum.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from doorlog.errors import DoorlogError, Location
from doorlog.grounding.arithmetic import evaluate
from doorlog.grounding.clausedb import Clause, ClauseDB, Kind, is_learnable
from doorlog.terms import TRUE, Var


@dataclass
class Parameter:
    """One learnable probability and the clause it annotates."""

    clause: Clause
    name: str
    """The clause without its probability, e.g. ``alarm :- fault(motor)``."""
    value: float

    @property
    def location(self) -> Location | None:
        return self.clause.probability.location

    @property
    def disjunction(self) -> int | None:
        return self.clause.group if self.clause.kind is Kind.AD else None


@dataclass
class Disjunction:
    """The heads of one annotated disjunction that has learnable heads."""

    heads: list[Clause]
    fixed_mass: float
    """Summed probability of its fixed (not learnable) heads."""


def find_parameters(db: ClauseDB, seed: int | None = 0) -> tuple[dict[int, Parameter],
                                                                  dict[int, Disjunction]]:
    """Parameters by clause index, and the disjunctions that hold some, by group."""
    rng = random.Random(seed)
    parameters: dict[int, Parameter] = {}
    heads: dict[int, list[Clause]] = {}
    for clause in db.clauses:
        if clause.kind is Kind.AD:
            heads.setdefault(clause.group, []).append(clause)
        if is_learnable(clause.probability):
            parameters[clause.index] = Parameter(clause, "", _start(clause, rng))
    _name_parameters(parameters)
    disjunctions = {}
    for group, clauses in heads.items():
        if any(c.index in parameters for c in clauses):
            fixed = sum(_fixed_probability(c) for c in clauses if c.index not in parameters)
            if fixed > 1.0 + 1e-9:
                raise DoorlogError(f"The fixed heads of an annotated disjunction sum to {fixed}",
                                   clauses[0].location)
            disjunctions[group] = Disjunction(clauses, fixed)
            normalise(parameters, disjunctions[group])
    return parameters, disjunctions


def normalise(parameters: dict[int, Parameter], disjunction: Disjunction) -> None:
    """Scale the learnable heads to the mass the fixed heads leave."""
    learnable = [parameters[c.index] for c in disjunction.heads if c.index in parameters]
    total = sum(p.value for p in learnable)
    room = max(0.0, 1.0 - disjunction.fixed_mass)
    for p in learnable:
        p.value = room * p.value / total if total > 0 else room / len(learnable)


def _start(clause: Clause, rng: random.Random) -> float:
    start = clause.probability.args[0]
    if type(start) is Var:
        return rng.uniform(0.1, 0.9)
    value = float(evaluate(start, clause.location))
    if not 0.0 <= value <= 1.0:
        raise DoorlogError(f"Not a valid starting probability: t({value})", clause.location)
    return value


def _fixed_probability(clause: Clause) -> float:
    return float(evaluate(clause.probability, clause.location))


def _name_parameters(parameters: dict[int, Parameter]) -> None:
    names: dict[str, list[Parameter]] = {}
    for p in parameters.values():
        clause = p.clause
        text = str(clause.head) if clause.body == TRUE else f"{clause.head} :- {clause.body}"
        names.setdefault(text, []).append(p)
    for text, same in names.items():
        for p in same:
            p.name = text if len(same) == 1 else f"{text} @ {p.location}"


def learnt_text(source: str, parameters: list[Parameter], file: str | None = None) -> str:
    """``source`` with every ``t(...)`` replaced by its parameter's learnt value.

    Comments and layout stay as they are.  ``file`` is the name the
    positions of ``source``'s own clauses carry (None for a main program
    file; a program text's name, if it was given one).
    """
    lines = source.split("\n")
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line) + 1)
    spans = []
    for p in parameters:
        location = p.location
        if location is None or location.file not in (None, file):
            raise DoorlogError(f"Cannot rewrite the parameter of {p.name}: it is not written "
                               "in the main program file", location)
        start = offsets[location.line - 1] + location.column - 1
        spans.append((start, _annotation_end(source, start, p), repr(float(p.value))))
    for start, end, text in sorted(spans, reverse=True):
        source = source[:start] + text + source[end:]
    return source


def _annotation_end(source: str, start: int, parameter: Parameter) -> int:
    """The offset just after the ``)`` closing the ``t(`` at ``start``."""
    opening = source.find("(", start)
    if not source.startswith("t", start) or source[start + 1:opening].strip():
        raise DoorlogError(f"Expected t(...) for {parameter.name}", parameter.location)
    depth = 0
    for offset in range(opening, len(source)):
        depth += {"(": 1, ")": -1}.get(source[offset], 0)
        if depth == 0:
            return offset + 1
    raise DoorlogError(f"Unclosed t( for {parameter.name}", parameter.location)
