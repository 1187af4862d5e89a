"""The grounder's bookkeeping: call tables, stack frames and the limits.

A ``Table`` is one tabled call pattern with its answers; a ``Frame`` is a
table being evaluated on the grounder's explicit stack.  The statuses and
DFS numbers follow Tarjan's SCC algorithm (see ``doorlog.grounding.engine``).
"""

from __future__ import annotations

import enum
from collections.abc import Generator
from dataclasses import dataclass, field

from doorlog.errors import Location
from doorlog.terms import Term, Term_


@dataclass(frozen=True)
class GroundingLimits:
    """Where grounding gives up on a program that would not terminate."""

    max_depth: int = 50_000
    """Nested calls to distinct goals (e.g. ``p(N) :- M is N+1, p(M)``)."""
    max_passes: int = 250
    """Fixpoint passes over one recursive set of calls (e.g. ``nat(s(X)) :- nat(X)``).

    A pass carries answers around a whole cycle of calls, so a recursion over
    a graph needs a few; a table that feeds itself one new answer a pass (a
    left recursion counting to N) needs N, and the cost grows with the square
    of the passes."""
    max_answers: int = 2_000_000
    """Answers over all tables."""
    max_findall_choices: int = 16
    """Probabilistic answers a findall/3 may enumerate subsets of."""


class Status(enum.Enum):
    NEW = "new"
    ACTIVE = "on the call stack"
    EVALUATED = "evaluated, its recursive set unfinished"
    STALE = "to re-evaluate in the next fixpoint pass"
    COMPLETE = "complete"


@dataclass(frozen=True)
class Assumed:
    """What the evidence forces, as grounding applies it (``Grounder.assume``)."""

    false_nodes: frozenset[int] = frozenset()
    true_nodes: frozenset[int] = frozenset()
    false_bodies: frozenset[frozenset[int]] = frozenset()
    """The bodies of the false atoms: a derivation of exactly one of them is false
    whatever it derives, even an answer with a node of its own (a scoped call's)."""
    settled: int = 0
    """Nodes up to this id were defined when the values were assumed: they get no
    more bodies (see ``Grounder.assume``)."""

    def __bool__(self) -> bool:
        return bool(self.false_nodes or self.true_nodes)

    def value(self, lit: int) -> bool | None:
        """A literal's forced value, None if the evidence leaves it open."""
        node = abs(lit)
        if node in self.false_nodes:
            return lit < 0
        if node in self.true_nodes:
            return lit > 0
        return None

    def refutes(self, lits: tuple[int, ...]) -> bool:
        """Whether a derivation (a conjunction of literals) is false in every world."""
        return any(self.value(lit) is False for lit in lits) or (
            frozenset(lits) in self.false_bodies)


@dataclass(eq=False)
class Table:
    goal: Term
    location: Location | None
    answers: dict[Term_, tuple[Term_, int]] = field(default_factory=dict)
    status: Status = Status.NEW
    index: int = -1
    low: int = -1
    final: list[tuple[Term_, int]] | None = None
    """The answer list once the table is complete (it no longer changes)."""
    known: list[tuple[Term_, int]] | None = None
    """``final`` as callers read it under the grounder's assumed values (``Grounder.assume``)."""
    proofs: list[tuple[Term_, int]] | None = None
    """For a findall/3 goal: one (answer, literal) per proof, in SLD order, so an
    answer with two proofs is there twice (as Prolog's findall/3 collects it)."""
    generation: int = 0
    """The clause database's generation when it was completed (see ClauseDB.generation)."""
    run: int = 0
    """The trampoline run that evaluates it (nested runs: try_call/N)."""
    scope: Term_ | None = None
    """For a call whose answers are its own (see ``doorlog.grounding.analysis``),
    its variant key, which keys its answers' nodes; None when they are shared."""


class Mode(enum.Enum):
    """Why a table is called: a negation or an aggregate needs it complete."""

    CALL = "call"
    NEGATION = "negation"
    AGGREGATE = "findall/3"
    """The proofs of a findall/3 goal."""
    PROOFS = "proofs"
    """The proofs of a call within the proofs of a findall/3 goal."""
    ALL = "all/3"
    """The answers of an all/3 or all_or_none/3 goal."""


PROOF_MODES = (Mode.AGGREGATE, Mode.PROOFS)
"""The modes served by a table of proofs rather than of answers."""
COMPLETE_MODES = (Mode.NEGATION, Mode.AGGREGATE, Mode.ALL)
"""The modes that need their table complete: it must not depend on the caller."""


@dataclass(eq=False)
class Frame:
    table: Table
    steps: Generator
    mode: Mode
    site: Location | None
    """Where the caller's negation or findall/3 is written, for cycle errors."""
    answers_at_start: int = 0
    reads_at_start: int = 0
    passes: int = 0
