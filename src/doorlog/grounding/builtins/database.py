"""Builtins that read the program's own clauses: ``clause/2`` and ``clause/3``."""

from __future__ import annotations

from collections.abc import Iterator

from doorlog.grounding.builtins import Args, check_mode, database_builtin, unified
from doorlog.grounding.clausedb import Clause, ClauseDB, Kind
from doorlog.grounding.unify import Bindings, rename
from doorlog.terms import Number, Term


def _clauses(db: ClauseDB, head, goal: Term) -> list[Clause]:
    """The clauses a call may read: its predicate's, or all of them for an open head.

    Annotated disjunctions are left out: ProbLog offers their heads as a list,
    which no callable head unifies with.
    """
    mode = check_mode((head, goal.args[1]), ["c*", "v*"], goal)
    found = db.matching(head) if mode == 0 else db.clauses
    return [c for c in found if c.kind is not Kind.AD]


def _read(clause: Clause, args: Args, probability: bool) -> Iterator[Bindings]:
    prob = clause.probability if clause.probability is not None else Number(1.0)
    parts = (clause.head, clause.body, prob) if probability else (clause.head, clause.body)
    copy = rename(Term("$clause", parts), {})
    return unified(*zip(args, copy.args, strict=True))


@database_builtin("clause", 2)
def clause2(db: ClauseDB, args: Args, goal: Term) -> Iterator[Bindings]:
    """``clause(?Head, ?Body)``: each clause of the program, with fresh variables."""
    for clause in _clauses(db, args[0], goal):
        yield from _read(clause, args, probability=False)


@database_builtin("clause", 3)
def clause3(db: ClauseDB, args: Args, goal: Term) -> Iterator[Bindings]:
    """``clause(?Head, ?Body, ?Probability)``; a rule's probability is 1.0."""
    for clause in _clauses(db, args[0], goal):
        yield from _read(clause, args, probability=True)


__all__ = ["clause2", "clause3"]
