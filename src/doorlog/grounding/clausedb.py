"""The clause database: parsed clause terms sorted into the kinds grounding needs.

ProbLog's clause forms map to ``Clause`` records:

==============================  ==========  =====================================
text                            kind        meaning
==============================  ==========  =====================================
``h :- b.`` / ``h.``            ``RULE``    deterministic
``p::h.``                       ``FACT``    one independent choice per ground call
``p::h :- b.``                  ``PRULE``   one choice per ground body instance
``p1::h1; p2::h2 :- b.``        ``AD``      one clause per head, sharing a group
==============================  ==========  =====================================

A negative head (``\\+h :- b.``, ``p::\\+h :- b.``) makes ``h`` false in the
worlds where that clause fires, whatever its positive clauses say.  As in
ProbLog, such a predicate is split: its positive clauses define ``'h$pos'``,
its negative ones ``'h$neg'``, and ``h :- 'h$pos', \\+ 'h$neg'.`` joins them.

Probabilities stay terms until grounding, because they may be arithmetic
(``1/3::d``) or bound by the body (``P::a(P) :- w(P)``).  A learnable
annotation ``t(_)`` / ``t(0.3)`` is kept as such for the learner.  Reading
files and running directives is the loader's job (``doorlog.loader``).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from doorlog.errors import DoorlogError, Location, ParseError
from doorlog.parser.reader import AGGREGATE
from doorlog.terms import TRUE, Term, Term_, Var, make_list, variables


class Kind(enum.Enum):
    RULE = "rule"
    FACT = "fact"
    PRULE = "probabilistic rule"
    AD = "annotated disjunction"


@dataclass(eq=False)
class Clause:
    head: Term
    body: Term_
    kind: Kind
    index: int
    """Position in the program: identifies the clause's random choices."""
    probability: Term_ | None = None
    group: int | None = None
    """For AD heads: the index shared by all heads of the disjunction."""
    head_position: int = 0
    location: Location | None = None
    source: Term_ = TRUE
    """The whole source clause; its variables identify a ground instance's choice."""
    goals: tuple[Term_, ...] = field(init=False)
    """The body's conjuncts, split once."""
    key: Term = field(init=False)
    """``'$'(X, ...)`` of the source's variables: bound, it names a ground instance."""
    heads_key: Term = field(init=False)
    """``'$'(X, ...)`` of the variables of all the atoms of an AD's heads (of the head
    otherwise): a ground instance must bind them all, as ProbLog requires."""

    def __post_init__(self) -> None:
        prob = self.probability if self.probability is not None else TRUE
        self.key = Term("$", tuple(variables(Term("$", (self.source, self.head, self.body,
                                                           prob)))))
        self.goals = tuple(conjuncts(self.body))
        atoms: tuple[Term_, ...] = (self.head,)
        if self.kind is Kind.AD and type(self.source) is Term and self.source.arity == 2:
            atoms = tuple(h.args[1] if type(h) is Term and h.functor == "::" else h
                          for h in _disjuncts(self.source.args[0]))
        self.heads_key = Term("$", tuple(variables(Term("$", atoms))))


def conjuncts(body: Term_) -> list[Term_]:
    """The goals of a conjunction ``a, (b, c)``, left to right (``true`` left out)."""
    goals = []
    stack = [body]
    while stack:
        goal = stack.pop()
        if type(goal) is Term and goal.functor == "," and goal.arity == 2:
            stack.append(goal.args[1])
            stack.append(goal.args[0])
        elif goal != TRUE:
            goals.append(goal)
    return goals


DECISION = 0.5
"""The placeholder probability of a decision's choice (a strategy fixes it to 0 or 1)."""


def is_decision(probability: Term_ | None) -> bool:
    """``?`` of decision-theoretic ProbLog's ``?::d.``"""
    return type(probability) is Term and probability.functor == "?" and probability.arity == 0


def is_learnable(probability: Term_ | None) -> bool:
    """``t(Start)`` or ``t(Start, X, ...)``: a probability the learner estimates."""
    return type(probability) is Term and probability.functor == "t" and probability.arity >= 1


def parameter_key(clause: Clause, probability: Term) -> Hashable:
    """The parameter a ground instance of a learnable clause takes its probability from.

    ``t(_)`` is one parameter per clause, keyed by the clause's index (so code
    that knows only such clauses indexes parameters by clause); ``t(_, X, ...)``
    is one per value of ``(X, ...)``, as in ProbLog: ``(index, values)``, with
    ``probability`` the instance's annotation.
    """
    if probability.arity == 1:
        return clause.index
    return clause.index, probability.args[1:]


class ClauseDB:
    """Clauses by predicate, with first-argument indexing for large predicates."""

    INDEX_THRESHOLD = 8

    def __init__(self, arguments: Sequence[str] = ()) -> None:
        self.clauses: list[Clause] = []
        self._by_key: dict[tuple[str, int], list[Clause]] = {}
        self._index: dict[tuple[str, int], dict[Term_, list[Clause]] | None] = {}
        self._ad_count = 0
        self._split: set[tuple[str, int]] = set()
        """Predicates with negative heads, whose positive clauses define ``'h$pos'``."""
        self.loaded: set[Path] = set()
        self.externs: dict[tuple[str, int], Callable] = {}
        """Predicates defined in Python, called as builtins (see
        ``doorlog.grounding.builtins.builtin_for``): those of the program's Python
        modules (``:- use_module('m.py')``) and of its Python libraries."""
        self.arguments = tuple(arguments)
        """What ``cmd_args/1`` gives: the program's command-line arguments
        (``doorlog query -a``)."""
        self.unknown_fails = False
        """``:- unknown(fail).`` was given: calls of undefined predicates fail."""
        self.generation = 0
        """How often clauses were asserted or retracted while grounding (library(assert)):
        answers found before the last change are found again."""

    def __contains__(self, key: tuple[str, int]) -> bool:
        """Whether the program defines the predicate (clauses, ``dynamic`` or a Python extern)."""
        return key in self._by_key or key in self.externs

    @property
    def mutable(self) -> bool:
        """Whether grounding can change the clauses: the program loaded library(assert)."""
        return ("assertz", 1) in self.externs

    def add(self, head: Term, body: Term_, kind: Kind, probability: Term_ | None = None,
            group: int | None = None, head_position: int = 0,
            location: Location | None = None, source: Term_ = TRUE,
            negative: bool = False) -> Clause:
        """Add a clause; ``negative`` for a head written ``\\+head``."""
        if negative:
            if head.key not in self._split:
                self._split_predicate(head, location)
            head = _part(head, NEGATIVE)
        elif head.key in self._split:
            head = _part(head, POSITIVE)
        return self._store(Clause(head, body, kind, len(self.clauses), probability, group,
                                  head_position, location, source))

    def retract(self, clause: Clause) -> None:
        """Take a clause out of its predicate (its index stays its own)."""
        self._by_key[clause.head.key].remove(clause)
        self._index.pop(clause.head.key, None)
        self.generation += 1

    def _store(self, clause: Clause) -> Clause:
        if clause.index == len(self.clauses):
            self.clauses.append(clause)
        else:
            self.clauses[clause.index] = clause
        self._by_key.setdefault(clause.head.key, []).append(clause)
        self._index.pop(clause.head.key, None)
        return clause

    def _split_predicate(self, head: Term, location: Location | None) -> None:
        """Move a predicate's clauses to its positive part and join the two parts."""
        self._split.add(head.key)
        for clause in self._by_key.pop(head.key, []):
            self._store(replace(clause, head=_part(clause.head, POSITIVE)))
        self._index.pop(head.key, None)
        general = Term(head.functor, tuple(Var() for _ in head.args), head.quoted)
        for part in (POSITIVE, NEGATIVE):  # defined, even while one part has no clause
            self._by_key.setdefault(_part(general, part).key, [])
        body = Term(",", (_part(general, POSITIVE),
                          Term("\\+", (_part(general, NEGATIVE),))))
        self._store(Clause(general, body, Kind.RULE, len(self.clauses), location=location))

    def declare(self, name: Term, arity: int) -> None:
        """A predicate that exists without clauses (``:- dynamic``): its calls fail."""
        key = Term(name.functor, tuple(Var() for _ in range(arity)), name.quoted).key
        self._by_key.setdefault(key, [])

    def new_group(self) -> int:
        self._ad_count += 1
        return self._ad_count - 1

    def matching(self, goal: Term) -> list[Clause]:
        """The clauses whose head may unify with ``goal`` (first-argument filter)."""
        clauses = self._by_key.get(goal.key, [])
        if len(clauses) < self.INDEX_THRESHOLD or not goal.args:
            return clauses
        first = goal.args[0]
        if type(first) is Var or (type(first) is Term and first.args):
            return clauses
        index = self._first_arg_index(goal.key, clauses)
        return index.get(first, index[None])

    def _first_arg_index(self, key, clauses: list[Clause]) -> dict:
        index = self._index.get(key)
        if index is None:
            open_clauses = [c for c in clauses if not _indexable(c.head.args[0])]
            groups: dict[Term_, list[Clause]] = {}
            for c in clauses:
                if _indexable(c.head.args[0]):
                    groups.setdefault(c.head.args[0], []).append(c)
            index = {arg: sorted(group + open_clauses, key=lambda d: d.index)
                     if open_clauses else group for arg, group in groups.items()}
            index[None] = open_clauses
            self._index[key] = index
        return index


POSITIVE, NEGATIVE = "$pos", "$neg"


def _part(head: Term, part: str) -> Term:
    """The head of a split predicate's positive or negative part: ``'h$pos'``."""
    return Term(head.functor + part, head.args, head.quoted, head.location)


def _indexable(arg: Term_) -> bool:
    return type(arg) is not Var and not (type(arg) is Term and arg.args)


def aggregated(head: Term_, body: Term_) -> tuple[Term_, Term_]:
    """ProbLog's aggregate clause ``p(G1, ..., avg<X>) :- Body`` as the rule that
    computes it: ``p(G1, ..., R) :- aggregate(avg, X, [G1, ...], Body, ([G1, ...], R))``
    (``aggregate/5`` is library(aggregate)'s); any other clause as it is."""
    if type(head) is Term and head.functor == ":" and head.arity == 2:  # scope:p(..., avg<X>)
        inner, rule = aggregated(head.args[1], body)
        return Term(":", (head.args[0], inner), head.quoted, head.location), rule
    if not (type(head) is Term and head.args and type(head.args[-1]) is Term
            and head.args[-1].functor == AGGREGATE and head.args[-1].arity == 2):
        return head, body
    function, value = head.args[-1].args
    group, result = make_list(head.args[:-1]), Var("Result")
    rule = Term("aggregate", (function, value, group, body, Term(",", (group, result))),
                location=head.location)
    return Term(head.functor, head.args[:-1] + (result,), head.quoted, head.location), rule


def add_clause(db: ClauseDB, head: Term_, body: Term_, location: Location | None) -> None:
    if type(head) is Term and head.functor == "::" and head.arity == 2:
        prob, atom = head.args
        atom, negative = _literal(atom, location)
        kind = Kind.FACT if body == TRUE else Kind.PRULE
        db.add(atom, body, kind, prob, location=location, negative=negative)
    elif type(head) is Term and head.functor == ";" and head.arity == 2:
        _add_disjunction(db, head, body, location)
    else:
        head, body = aggregated(head, body)
        atom, negative = _literal(head, location)
        db.add(atom, body, Kind.RULE, location=location, negative=negative)


def _add_disjunction(db: ClauseDB, head: Term, body: Term_, location: Location | None) -> None:
    heads = _disjuncts(head)
    group = db.new_group()
    for position, choice in enumerate(heads):
        if not (type(choice) is Term and choice.functor == "::" and choice.arity == 2):
            raise ParseError(f"Annotated disjunction head without probability: {choice}",
                             location)
        prob, atom = choice.args
        atom, negative = _literal(atom, location)
        db.add(atom, body, Kind.AD, prob, group, position, location, Term(";", (head, body)),
               negative)


def _disjuncts(term: Term_) -> list[Term_]:
    result = []
    while type(term) is Term and term.functor == ";" and term.arity == 2:
        result.append(term.args[0])
        term = term.args[1]
    result.append(term)
    return result


def _literal(head: Term_, location: Location | None) -> tuple[Term, bool]:
    """A clause head's atom, and whether it is negated (``\\+h``)."""
    negative = type(head) is Term and head.functor == "\\+" and head.arity == 1
    atom = head.args[0] if negative else head
    if type(atom) is not Term:
        raise DoorlogError(f"Invalid clause head: {head}", location)
    return atom, negative
