"""Solving one goal of a clause body: conjunctions, control, builtins and calls.

``GoalSolver`` is the part of :class:`doorlog.grounding.engine.Grounder` that
takes a goal apart.  Its methods are generators: a call of a user predicate
*yields* a request ``(goal, mode, location)``, which the engine's trampoline
answers with the call's table (see the engine module), so no Python recursion
grows with the program.  A solution is ``(bindings, literals)``: the
variables the goal binds, and the ground-program literals it holds under.
Calls of deterministic predicates skip the tables: the SLD solver answers
them (``doorlog.grounding.sld``).
"""

from __future__ import annotations

from collections.abc import Sequence

from doorlog.errors import (
    CallModeError,
    DoorlogError,
    GroundingLimitError,
    IndirectCallCycleError,
    Location,
)
from doorlog.grounding.analysis import deterministic_predicates
from doorlog.grounding.arithmetic import number_term
from doorlog.grounding.builtins import CONTROL, builtin_for, callable_goal
from doorlog.grounding.clausedb import conjuncts
from doorlog.grounding.sld import Fallback
from doorlog.grounding.tables import Mode
from doorlog.grounding.unify import Bindings, rename, substitute, unify, variant_key
from doorlog.terms import (
    NIL,
    String,
    Term,
    Term_,
    Var,
    is_ground,
    list_items,
    make_list,
)

Literals = tuple[int, ...]
Solution = tuple[Bindings, Literals]
Answers = list[tuple[Term_, int]]
"""A table's answers: (instance of the call, literal; 0 when certainly true)."""


def _flat(chain: tuple) -> Literals:
    """The literals of a chain ``(newest, (older, (... ())))``, oldest first."""
    parts = []
    while chain:
        parts.append(chain[0])
        chain = chain[1]
    return tuple(lit for part in reversed(parts) for lit in part)


class GoalSolver:
    """Generators that solve goals for the engine (mixed into ``Grounder``)."""


    def _solve_conj(self, goals: Sequence[Term_], bindings: Bindings, calls: Mode = Mode.CALL):
        """Solutions of a conjunction, in SLD order; ``calls``: the mode of its calls
        (``Mode.PROOFS`` to get one solution per proof).

        Depth-first, as Prolog proves it: each solution of a goal is carried
        through the rest before the next is tried, so side effects (``write/1``)
        come in proof order.  One store of bindings is extended and undone
        through a trail, and literals are chained, so a long conjunction costs
        linear time: nothing is copied per goal, only per solution.
        """
        solutions: list[Solution] = []
        store = dict(bindings)
        trail: list[tuple[Var, Term_ | None]] = []   # (variable, value it had, or None)
        stack: list[tuple[int, int, Bindings, tuple]] = [(0, 0, {}, ())]
        while stack:
            index, height, ext, lits = stack.pop()
            while len(trail) > height:
                var, old = trail.pop()
                if old is None:
                    del store[var]
                else:
                    store[var] = old
            for var, value in ext.items():
                trail.append((var, store.get(var)))
                store[var] = value
            if index == len(goals):
                solutions.append((dict(store), _flat(lits)))
                continue
            found = yield from self._solve_goal(substitute(goals[index], store), calls)
            below = len(trail)
            stack.extend((index + 1, below, more_bindings, (more, lits) if more else lits)
                         for more_bindings, more in reversed(found))
        return solutions

    def _solve_goal(self, goal: Term_, calls: Mode = Mode.CALL):
        """All solutions of one instantiated goal: (new bindings, literals) pairs."""
        goal = callable_goal(goal, None)
        signature = (goal.functor, goal.arity)
        if signature in CONTROL:
            return (yield from self._solve_control(goal, signature, calls))
        builtin = builtin_for(goal, self.db)
        if builtin is not None:
            return [(ext, ()) for ext in builtin(goal.args, goal)]
        self.check_defined(goal)
        if self._is_deterministic(goal):
            solved = self._solve_deterministic(goal, calls)
            if solved is not None:
                return solved
        answers = yield (goal, calls, goal.location)
        return _match_answers(goal, answers)

    def _is_deterministic(self, goal: Term) -> bool:
        if self._deterministic is None or self._deterministic[0] != self.db.generation:
            self._deterministic = (self.db.generation, deterministic_predicates(self.db))
        return goal.key in self._deterministic[1]

    def _solve_deterministic(self, goal: Term, calls: Mode) -> list[Solution] | None:
        """A deterministic call's solutions by SLD resolution (one per proof for
        findall/3, one per answer otherwise), or None where it needs a table."""
        try:
            instances = self._solver.solutions(goal)
        except Fallback:
            self._deterministic[1].discard(goal.key)  # it recurses: table it from now on
            return None
        if calls is Mode.CALL:
            instances = list({variant_key(i): i for i in instances}.values())
        return _match_answers(goal, [(instance, 0) for instance in instances])

    def _solve_control(self, goal: Term, signature, calls: Mode):
        name = signature[0]
        if name == "true":
            return [({}, ())]
        if name in ("fail", "false"):
            return []
        if name == ",":
            return (yield from self._solve_conj(conjuncts(goal), {}, calls))
        if name == ";":
            return (yield from self._disjunction_solutions(goal, calls))
        if name == "->":
            return (yield from self._if_then_else(*goal.args, Term("fail"), goal.location,
                                                  calls))
        if name in ("\\+", "not"):
            return (yield from self._negation(goal.args[0], goal.location))
        if name == "forall":
            cond, action = goal.args
            check = Term(",", (cond, Term("\\+", (action,), location=goal.location)))
            return (yield from self._negation(check, goal.location))
        if name == "findall":
            return (yield from self._findall(*goal.args, location=goal.location))
        if name == "try_call":
            return self._try_call(goal)
        if name == "subquery":
            return self._subquery(goal)
        return (yield from self._findall(*goal.args, location=goal.location, distinct=True,
                                         allow_empty=name == "all_or_none"))

    def _try_call(self, goal: Term) -> list[Solution]:
        """``try_call(G, ...)``: as ``call``, but a call that raises an error fails.

        The goal is solved by a run of its own (``Grounder.solve``), so that its
        error can be caught here; a recursion through try_call/N is an error.
        """
        target = callable_goal(Term("call", goal.args, location=goal.location), goal.location)
        try:
            answers = self.solve(target)
        except IndirectCallCycleError:
            raise
        except DoorlogError:
            return []
        return _match_answers(target, answers)

    def _subquery(self, goal: Term) -> list[Solution]:
        """``subquery(Goal, P)`` and ``subquery(Goal, P, Evidence)``: P is the
        probability of each answer of Goal given the evidence (a list of atoms,
        ``\\+ atom`` for a false one), computed by a query of its own."""
        if goal.arity == 5:
            _check_semiring(*goal.args[3:], goal)
        query, probability = goal.args[:2]
        evidence = list_items(goal.args[2])[0] if goal.arity >= 3 else []
        if type(query) is not Term or type(probability) is not Var:
            raise CallModeError(f"subquery needs a goal and an unbound probability, not "
                                f"{query} and {probability}", goal.location)
        if self.subquery is None:
            raise CallModeError("subquery/N needs a program to run in", goal.location)
        solutions = []
        for answer, value in self.subquery(query, evidence):
            bindings: Bindings = {}
            if unify(query, rename(answer, {}), bindings) and unify(
                    probability, number_term(value), bindings):
                solutions.append((bindings, ()))
        return solutions

    def _disjunction_solutions(self, goal: Term, calls: Mode):
        """The solutions of each branch of ``a ; b ; ...`` in turn (a loop, not
        recursion: a body may have thousands of branches)."""
        results = []
        while True:
            left, right = goal.args
            if type(left) is Term and left.functor == "->" and left.arity == 2:
                return results + (yield from self._if_then_else(*left.args, right,
                                                                goal.location, calls))
            results += yield from self._solve_goal(left, calls)
            if not (type(right) is Term and right.functor == ";" and right.arity == 2):
                return results + (yield from self._solve_goal(right, calls))
            goal = right

    def _sub_answers(self, goal: Term_, location: Location | None, mode: Mode):
        """The answers of a goal evaluated as a table of its own (for \\+ and findall)."""
        goal = callable_goal(goal, location)
        if goal.location is None:
            goal = Term(goal.functor, goal.args, goal.quoted, location)
        self.check_defined(goal)
        return (yield (goal, mode, location))

    def _negation(self, goal: Term_, location: Location | None):
        goal = _without_double_negations(goal)
        answers = yield from self._sub_answers(goal, location, Mode.NEGATION)
        if not answers:
            return [({}, ())]
        lits = [lit for _, lit in answers]
        if 0 in lits:
            return []
        return [({}, (-self._disjunction(lits),))]

    def _disjunction(self, lits: list[int]) -> int:
        """A node true when any of the literals is (the literal itself if only one)."""
        unique = sorted(set(lits))
        if len(unique) == 1:
            return unique[0]
        node = self.program.atom_node(("$or", tuple(unique)))
        for lit in unique:
            self.program.add_body(node, (lit,))
        return node

    def _if_then_else(self, cond: Term_, then: Term_, otherwise: Term_, location,
                      calls: Mode):
        """Prolog's commit on a deterministic condition; ``(C, T) ; (\\+ C, E)`` otherwise."""
        solutions = yield from self._solve_goal(cond)
        if not solutions:
            return (yield from self._solve_goal(otherwise, calls))
        if not solutions[0][1]:
            return (yield from self._solve_conj([then], solutions[0][0], calls))
        results = []
        for bindings, lits in solutions:
            for b, more in (yield from self._solve_conj([then], bindings, calls)):
                results.append((b, lits + more))
        for b, lits in (yield from self._negation(cond, location)):
            for b2, more in (yield from self._solve_conj([otherwise], b, calls)):
                results.append((b2, lits + more))
        return results

    def _findall(self, template: Term_, goal: Term_, result: Term_, location,
                 distinct: bool = False, allow_empty: bool = True):
        """A list per possible world: the template of every proof true in it.

        With ``distinct`` (ProbLog's all/3 and all_or_none/3) every answer of
        the goal once instead, and without ``allow_empty`` no empty list (all/3
        fails where findall/3 gives []).
        """
        _, tail = list_items(result)
        if type(tail) is not Var and tail != NIL:
            raise CallModeError(f"findall/3 needs a variable or a list as its result, "
                                f"not {result}", location)
        mode = Mode.ALL if distinct else Mode.AGGREGATE
        answers = yield from self._sub_answers(goal, location, mode)
        items = []
        simplest = self.program.simplest_literal  # the goal's table is complete
        for term, lit in answers:
            b: Bindings = {}
            unify(goal, rename(term, {}), b)
            items.append((substitute(template, b), simplest(lit) if lit else 0))
        # Answers with the same literal stand or fall together: one bit each.
        uncertain = list(dict.fromkeys(lit for _, lit in items if lit))
        if len(uncertain) > self.limits.max_findall_choices:
            raise GroundingLimitError(
                f"findall/3 over {len(uncertain)} probabilistic answers would need "
                f"2^{len(uncertain)} result lists (limit {self.limits.max_findall_choices})",
                location)
        solutions = []
        for mask in range(2 ** len(uncertain)):
            chosen = {lit for bit, lit in enumerate(uncertain) if mask >> bit & 1}
            elements = [t for t, lit in items if not lit or lit in chosen]
            if not elements and not allow_empty:
                continue
            lits = tuple(lit if lit in chosen else -lit for lit in uncertain)
            b = {}
            if unify(result, make_list(elements), b):
                solutions.append((b, lits))
        return solutions


SEMIRINGS = ("prob", "logprob")
"""The semirings subquery/5 takes: both give the probability (log space is how)."""


def _check_semiring(semiring: Term_, evaluator: Term_, goal: Term) -> None:
    """subquery/5's semiring and evaluator (any evaluator: doorlog's answer is exact)."""
    if not (type(semiring) is String and semiring.value in SEMIRINGS
            and type(evaluator) is String):
        raise CallModeError(f"subquery/5 takes a semiring among "
                            f"{', '.join(repr(n) for n in SEMIRINGS)} and an evaluator name, "
                            f"as strings, not {semiring} and {evaluator}", goal.location)


def _match_answers(goal: Term, answers: Answers) -> list[Solution]:
    results = []
    for term, lit in answers:
        if not is_ground(term):
            term = rename(term, {})
        ext: Bindings = {}
        if unify(goal, term, ext):
            results.append((ext, (lit,) if lit else ()))
    return results


def _is_negation(goal: Term_) -> bool:
    return type(goal) is Term and goal.arity == 1 and goal.functor in ("\\+", "not")


def _without_double_negations(goal: Term_) -> Term_:
    """The argument of a negation with doubled negations taken off: ``\\+ \\+ \\+ G`` is
    ``\\+ G``, since a negation binds nothing and a doubled one's node is the goal's.
    A chain of n negations is then one table, not n tables each keyed by the rest of
    the chain (O(n^2) time and memory when the goal has variables)."""
    while _is_negation(goal) and _is_negation(goal.args[0]):
        goal = goal.args[0].args[0]
    return goal

