"""Depth-first SLD resolution for deterministic predicates: Prolog's speed, no tables.

Tabling gives every call its own table of answers, which is what probabilistic
programs need (each answer becomes a node of the ground program), but a
recursion that produces answers, such as ``member(X, L)`` over a list of n
elements, then keeps n tables of up to n answers: n^2/2 answers for n
solutions.  Calls of *deterministic* predicates (see
``doorlog.grounding.analysis``) have answers true in every world, so the
grounder hands them to this solver instead, which finds their solutions as
Prolog does, in linear time.

The solver is a small abstract machine without Python recursion: a
continuation (a linked list of goals, each with the call it belongs to), a
stack of choice points, and one store of variable bindings undone through a
trail on backtracking.  Two things keep it as safe as tabling:

- A call that is a variant of one of its ancestors in the proof (a path
  around a cycle, ``nat(X)`` enumerating forever) would never end; the
  solver then gives up (``Fallback``) and the grounder tables the call,
  whose fixpoint ends where SLD resolution does not.  The ancestors are
  compared at depths 64, 128, 256 ..., so the check costs O(1) a call, and
  a proof deeper than ``GroundingLimits.max_depth`` gives up too.
- A call met a second time with the same arguments is solved to the end
  at once, and its solutions remembered: later calls are answered from
  memory, so naive Fibonacci stays linear as with tables.  Calls met once,
  like the suffixes of a list, are not remembered, and nothing is done
  when they return (a proof of ``member/2`` at depth d would otherwise pass
  d returns, as in Prolog without last-call optimisation).

Solutions come in SLD order, one per proof, as findall/3 needs them.

>>> from doorlog.loader import load_text
>>> from doorlog.grounding.clausedb import ClauseDB
>>> from doorlog.grounding.tables import GroundingLimits
>>> from doorlog.parser import parse_term
>>> db = ClauseDB()
>>> load_text(db, "m(X, [X|_]). m(X, [_|T]) :- m(X, T).", None, None)
>>> [str(s) for s in Solver(db, GroundingLimits()).solutions(parse_term("m(X, [a, b, a])"))]
['m(a,[a, b, a])', 'm(b,[a, b, a])', 'm(a,[a, b, a])']
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import chain

from doorlog.errors import CallModeError
from doorlog.grounding.builtins import CONTROL, builtin_for, callable_goal
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.tables import GroundingLimits
from doorlog.grounding.unify import (
    Bindings,
    rename,
    renamed_instance,
    substitute,
    unify,
    unify_renamed,
    variant_key,
)
from doorlog.terms import NIL, Term, Term_, Var, is_ground, list_items, make_list


class Fallback(Exception):
    """The call needs tabling: its proofs go deeper than the limit (a recursion
    that SLD resolution does not leave)."""


class _Store(dict):
    """Variable bindings; every new one goes on the trail, so that it can be undone."""

    __slots__ = ("trail",)

    def __init__(self) -> None:
        super().__init__()
        self.trail: list[Var] = []

    def __setitem__(self, var: Var, value: Term_) -> None:
        dict.__setitem__(self, var, value)
        self.trail.append(var)

    def undo(self, height: int) -> None:
        trail = self.trail
        while len(trail) > height:
            dict.__delitem__(self, trail.pop())


@dataclass(frozen=True, slots=True)
class _Cut:
    """Drop the choice points from ``height`` on; with ``fail``, then backtrack."""

    height: int
    fail: bool = False


_Frame = tuple | None
"""The call a goal belongs to: ``(variant key, depth, parent frame)``; None at the top."""
_Cont = tuple | None
"""A continuation: ``(goal, frame, rest)``, the goals still to prove, or None.
A clause's body goal is ``(goal, renaming)`` until it is proved (see
``_clauses``)."""
LOOP_CHECK_FROM = 64
"""The first depth at which a call is compared with its ancestors."""


@dataclass(frozen=True, slots=True)
class _Choice:
    """A choice point: the trail height to undo to, and the (bindings,
    continuation) pairs still to resume with."""

    trail: int
    options: Iterator[tuple[Bindings, _Cont]]


class Solver:
    """Solves goals of deterministic predicates against one clause database."""

    def __init__(self, db: ClauseDB, limits: GroundingLimits):
        self.db = db
        self.limits = limits
        self._memo: dict[Term_, list[Term_]] = {}
        """The solutions of remembered calls, by the call's variant key."""
        self._seen: dict[Term_, int] = {}
        self._generation = db.generation
        """How often each call variant has been met (the second time, it is remembered)."""

    def solutions(self, goal: Term) -> list[Term_]:
        """Every instance of ``goal`` that SLD resolution proves, one per proof."""
        if self._generation != self.db.generation:  # clauses asserted or retracted since
            self._memo.clear()
            self._seen.clear()
            self._generation = self.db.generation
        store = _Store()
        found: list[Term_] = []
        try:
            self._run(goal, store, lambda: found.append(substitute(goal, store)))
        except RecursionError:  # findall/3 nested as deep as the recursion around it
            raise Fallback(f"findall/3 nested too deeply in {goal.signature}") from None
        return found

    # --- the machine ---------------------------------------------------------------

    def _run(self, goal: Term_, store: _Store, on_solution: Callable[[], None],
             frame: _Frame = None) -> None:
        """Prove ``goal``, calling ``on_solution`` at each proof; its bindings undone after.

        With a ``frame``, ``goal`` is that frame's call, proved from its clauses.
        """
        choices: list[_Choice] = []
        base = len(store.trail)
        if frame is None:
            cont = (goal, None, None)
        else:
            cont = self._choose(self._clauses(goal, frame, None), choices, store)
        while cont is not _FAILED:
            if cont is None:
                on_solution()
                cont = self._backtrack(choices, store)
            else:
                cont = self._step(*cont, choices, store)
        store.undo(base)

    def _step(self, goal, frame: _Frame, cont: _Cont, choices: list[_Choice], store: _Store):
        """Prove the first goal of a continuation: the continuation that follows."""
        kind = type(goal)
        if kind is _Cut:
            del choices[goal.height:]
            return self._backtrack(choices, store) if goal.fail else cont
        if kind is tuple:
            goal = callable_goal(renamed_instance(goal[0], goal[1], store), None)
        else:
            goal = callable_goal(substitute(goal, store), None)
        name, arity = goal.functor, len(goal.args)
        if arity == 2 and name == ",":
            return (goal.args[0], frame, (goal.args[1], frame, cont))
        if arity == 0 and name == "true":
            return cont
        if arity == 0 and name in ("fail", "false"):
            return self._backtrack(choices, store)
        if arity == 2 and name == ";":
            left, right = goal.args
            if type(left) is Term and left.functor == "->" and left.arity == 2:
                return self._if_then_else(*left.args, right, frame, cont, choices, store)
            choices.append(_Choice(len(store.trail), iter([({}, (right, frame, cont))])))
            return (left, frame, cont)
        if arity == 2 and name == "->":
            return self._if_then_else(*goal.args, Term("fail"), frame, cont, choices, store)
        if arity == 1 and name in ("\\+", "not"):
            choices.append(_Choice(len(store.trail), iter([({}, cont)])))
            return (goal.args[0], frame, (_Cut(len(choices) - 1, fail=True), frame, None))
        if arity == 2 and name == "forall":
            check = Term(",", (goal.args[0], Term("\\+", (goal.args[1],))))
            return (Term("\\+", (check,)), frame, cont)
        if arity == 3 and name in ("findall", "all", "all_or_none"):
            return self._findall(goal, cont, choices, store)
        builtin = builtin_for(goal, self.db)
        if builtin is not None:
            options = ((bindings, cont) for bindings in builtin(goal.args, goal))
            return self._choose(options, choices, store)
        if (name, arity) in CONTROL:  # try_call/N, subquery/N: the tabled engine's
            raise Fallback(f"{name}/{arity} is run by the tabled engine")
        return self._call(goal, frame, cont, choices, store)

    def _backtrack(self, choices: list[_Choice], store: _Store):
        """Resume the most recent choice point: the continuation it gives, or _FAILED."""
        while choices:
            choice = choices[-1]
            store.undo(choice.trail)
            for bindings, cont in choice.options:
                _bind(bindings, store)
                return cont
            choices.pop()
        return _FAILED

    def _choose(self, options: Iterator[tuple[Bindings, _Cont]], choices: list[_Choice],
                store: _Store):
        """Enter the first of the (bindings, continuation) options; a choice point keeps
        the others, and is not made when there is no other (a deterministic call
        leaves nothing on the stack)."""
        first = next(options, None)
        if first is None:
            return self._backtrack(choices, store)
        second = next(options, None)
        if second is not None:
            choices.append(_Choice(len(store.trail), chain((second,), options)))
        _bind(first[0], store)
        return first[1]

    def _if_then_else(self, cond: Term_, then: Term_, otherwise: Term_, frame: _Frame,
                      cont: _Cont, choices: list[_Choice], store: _Store):
        """Commit to the first proof of the condition, as Prolog does."""
        height = len(choices)
        choices.append(_Choice(len(store.trail), iter([({}, (otherwise, frame, cont))])))
        return (cond, frame, (_Cut(height), frame, (then, frame, cont)))

    def _findall(self, goal: Term, cont: _Cont, choices: list[_Choice], store: _Store):
        template, inner, result = goal.args
        _, tail = list_items(result)
        if type(tail) is not Var and tail != NIL:
            raise CallModeError(f"findall/3 needs a variable or a list as its result, "
                                f"not {result}", goal.location)
        found: list[tuple[Term_, Term_]] = []
        self._run(inner, store,
                  lambda: found.append((substitute(template, store), substitute(inner, store))))
        if goal.functor == "findall":
            items = [item for item, _ in found]
        else:  # all/3, all_or_none/3: each answer of the goal once, as its table has them
            items = list({variant_key(answer): item for item, answer in found}.values())
            if not items and goal.functor == "all":
                return self._backtrack(choices, store)
        bindings: Bindings = {}
        if not unify(result, make_list(items), bindings, lenient_quotes=True):
            return self._backtrack(choices, store)
        _bind(bindings, store)
        return cont

    def _call(self, goal: Term, parent: _Frame, cont: _Cont, choices: list[_Choice],
              store: _Store):
        key = variant_key(goal)
        depth = parent[1] + 1 if parent else 1
        if depth > self.limits.max_depth:
            raise Fallback(f"{goal.signature} nests deeper than {self.limits.max_depth} calls")
        if depth >= LOOP_CHECK_FROM and depth & (depth - 1) == 0:
            _check_ancestors(key, goal, parent)
        known = self._memo.get(key)
        if known is not None:
            return self._choose(((b, cont) for b in _instances(goal, known)), choices, store)
        frame = (key, depth, parent)
        seen = self._seen[key] = self._seen.get(key, 0) + 1
        if seen > 1:  # met before: solve it to the end and remember its solutions
            known = []
            self._run(goal, store, lambda: known.append(substitute(goal, store)), frame)
            self._memo[key] = known
            return self._choose(((b, cont) for b in _instances(goal, known)), choices, store)
        return self._choose(self._clauses(goal, frame, cont), choices, store)

    def _clauses(self, goal: Term, frame: _Frame, cont: _Cont
                 ) -> Iterator[tuple[Bindings, _Cont]]:
        """Each matching clause: its head's bindings, and its body to prove, each
        goal renamed when it is proved (a failing goal spares the rest's copies)."""
        first = goal.args[0] if goal.args else None
        for clause in self.db.matching(goal):
            if first is not None and _clash(clause.head.args[0], first):
                continue  # known not to unify: spare the renaming
            mapping: dict[Var, Term_] = {}
            bindings: Bindings = {}
            if unify_renamed(clause.head, goal, mapping, bindings):
                body = cont
                for sub in reversed(clause.goals):
                    body = ((sub, mapping), frame, body)
                yield bindings, body


_FAILED = object()
"""What the machine returns when no choice point is left."""


def _bind(bindings: Bindings, store: _Store) -> None:
    """Apply an option's bindings.  Every option is computed against the goal as it
    stood when its choice was made, so its variables are unbound in the store
    (undone to that height) and need no unification again."""
    for var, value in bindings.items():
        store[var] = value


def _check_ancestors(key: Term_, goal: Term, frame: _Frame) -> None:
    while frame is not None:
        if frame[0] == key:
            raise Fallback(f"{goal.signature} calls a variant of itself")
        frame = frame[2]


def _clash(a: Term_, b: Term_) -> bool:
    """True if two terms' principal functors differ (so they cannot unify)."""
    kind = type(a)
    if kind is Var or type(b) is Var:
        return False
    if kind is not type(b):
        return True
    if kind is Term:
        return a.functor != b.functor or len(a.args) != len(b.args) or a.quoted != b.quoted
    return a != b


def _instances(goal: Term, solutions: list[Term_]) -> Iterator[Bindings]:
    for solution in solutions:
        bindings: Bindings = {}
        if unify(goal, solution if is_ground(solution) else rename(solution, {}), bindings):
            yield bindings


__all__ = ["Fallback", "Solver"]
