"""Builtins that read or change the program's own clauses: ``clause/2,3``, and
library(assert)'s ``assertz/1``, ``retract/1`` ... (installed by the library).

Changing the program while it is ground is ProbLog's restricted sense of
assert: a clause joins or leaves the database at once, every table complete
by then is evaluated again when next called (``ClauseDB.generation``), and
what the ground program already holds stays (an answer derived before a
retract is not taken back).
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from types import MappingProxyType

from doorlog.errors import CallModeError
from doorlog.grounding.builtins import Args, check_mode, database_builtin, unified
from doorlog.grounding.clausedb import Clause, ClauseDB, Kind, add_clause
from doorlog.grounding.unify import Bindings, rename
from doorlog.terms import TRUE, Number, Term, Term_, Var, format_term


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




# --- library(assert): clauses added and taken away while the program runs ---------------


def _parts(term: Term_, goal: Term) -> tuple[Term, Term_]:
    """The head and body of a clause given as a term (``h``, ``(h :- b)``, ``p::h``)."""
    if type(term) is Term and term.functor == ":-" and term.arity == 2:
        head, body = term.args
    else:
        head, body = term, TRUE
    if type(head) is Var or type(head) is not Term:
        raise CallModeError(f"Cannot assert or retract {format_term(term)}: its head is "
                            f"not callable", goal.location)
    return head, body


def assertz(db: ClauseDB, args: Args, goal: Term) -> Iterator[Bindings]:
    """``assertz(Clause)`` (and ``asserta``, which ProbLog adds last too): the clause,
    with fresh variables, joins the program; answers found before are found again."""
    head, body = _parts(rename(args[0], {}), goal)
    add_clause(db, head, body, goal.location)
    db.generation += 1
    yield {}


def retract(db: ClauseDB, args: Args, goal: Term) -> Iterator[Bindings]:
    """``retract(Clause)``: the first clause that unifies leaves the program."""
    head, body = _parts(args[0], goal)
    for clause in db.matching(head if not (type(head) is Term and head.functor == "::")
                              else head.args[1]):
        copy = rename(Term("$clause", (clause.head, clause.body)), {})
        for bindings in unified((head, copy.args[0]), (body, copy.args[1])):
            db.retract(clause)
            yield bindings
            return


def retractall(db: ClauseDB, args: Args, goal: Term) -> Iterator[Bindings]:
    """``retractall(Head)``: every clause whose head unifies leaves the program."""
    head = args[0]
    if type(head) is not Term:
        raise CallModeError(f"retractall needs a callable head, not {format_term(head)}",
                            goal.location)
    for clause in list(db.matching(head)):
        if any(True for _ in unified((head, rename(clause.head, {})))):
            db.retract(clause)
    yield {}


ASSERT = MappingProxyType({("assertz", 1): assertz, ("asserta", 1): assertz,
                           ("retract", 1): retract, ("retractall", 1): retractall})
"""library(assert)'s predicates, which ``install_assert`` gives a program."""


def install_assert(db: ClauseDB) -> None:
    """``:- use_module(library(assert)).``: the program gets assertz/1, asserta/1,
    retract/1 and retractall/1 (ProbLog's, in Python there too)."""
    for key, function in ASSERT.items():
        db.externs[key] = functools.partial(_bound, function, db)


def _bound(function, db: ClauseDB, args: Args, goal: Term) -> Iterator[Bindings]:
    return function(db, args, goal)


__all__ = ["ASSERT", "clause2", "clause3", "install_assert"]
