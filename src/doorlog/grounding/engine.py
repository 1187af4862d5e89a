"""Tabled SLD resolution that builds the relevant ground program.

Every call to a user predicate is tabled: a ``Table`` holds the call pattern
and its answers, each answer an instance of the call with the ground-program
node that says when it holds.  A clause body is solved left to right as a
join: all partial solutions of the first goals, extended goal by goal.  So a
table's answers are complete sets and duplicate derivations collapse into one
node with several bodies.

No Python recursion grows with the data.  Evaluating a table is a generator
that *yields* a request whenever it needs the answers of another call; one
trampoline loop (``_run``) drives the generators from an explicit stack.
Recursive calls are handled as in Tarjan's SCC algorithm: a call to a table
still on the stack gets the answers found so far, and the leader of the
strongly connected set of tables re-runs it until no new answers appear (the
least fixpoint).  A negated call into an unfinished set is a negative cycle, and
a findall/3 over one is an indirect cycle (its answer list would not be final).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping

from doorlog.errors import (
    GroundingLimitError,
    IndirectCallCycleError,
    InvalidValue,
    Location,
    NegativeCycle,
    NonGroundProbabilisticClause,
    UnknownClause,
)
from doorlog.grounding.analysis import (
    goal_is_sensitive,
    sensitive_predicates,
)
from doorlog.grounding.arithmetic import evaluate
from doorlog.grounding.builtins import CONTROL, builtin_for, callable_goal
from doorlog.grounding.clausedb import (
    DECISION,
    Clause,
    ClauseDB,
    Kind,
    is_decision,
    is_learnable,
    parameter_key,
)
from doorlog.grounding.goals import Answers, GoalSolver, Literals
from doorlog.grounding.ground_program import CERTAIN, GroundProgram
from doorlog.grounding.sld import Solver
from doorlog.grounding.tables import (
    COMPLETE_MODES,
    PROOF_MODES,
    Assumed,
    Frame,
    GroundingLimits,
    Mode,
    Status,
    Table,
)
from doorlog.grounding.unify import Bindings, rename, substitute, unify, variant_key
from doorlog.terms import TRUE, Term, Term_, Var, format_brief, is_ground

Subquery = Callable[[Term, list[Term_]], list[tuple[Term_, float]]]
"""(goal, evidence atoms) -> (answer, probability) pairs: see ``Grounder.subquery``."""

_PUSHED = object()
_RAISE = "; if it does end, raise the limit (GroundingLimits({}=...), doorlog query --{})"


class Grounder(GoalSolver):
    """Grounds calls against a clause database into one shared ``GroundProgram``."""

    def __init__(self, db: ClauseDB, limits: GroundingLimits | None = None,
                 learnable: Mapping[Hashable, float] | None = None,
                 subquery: Subquery | None = None, decisions: bool = False):
        self.db = db
        self.decisions = decisions
        """Whether ``?::d`` decision facts are choices (of placeholder probability
        ``DECISION``, fixed per strategy by ``doorlog.tasks.dt``); else ``?`` is an
        unknown arithmetic function, as in ProbLog's other tasks."""
        self.subquery = subquery
        """How ``subquery/2,3`` computes probabilities: a query in a program of
        its own (``Program`` gives one; grounding cannot run inference itself)."""
        self.limits = limits or GroundingLimits()
        self.learnable = {} if learnable is None else learnable
        """Current values of learnable ``t(...)`` probabilities, by parameter key
        (:func:`~doorlog.grounding.clausedb.parameter_key`); read with ``get``, so a
        learner may create a parameter when its first instance is ground."""
        self.program = GroundProgram()
        self._tables: dict[Term_, Table] = {}
        self._sensitive: tuple[int, set[tuple[str, int]]] | None = None
        self._deterministic: tuple[int, set[tuple[str, int]]] | None = None
        """Predicates whose calls the SLD solver answers (see ``doorlog.grounding.sld``)."""
        self._solver = Solver(db, self.limits)
        self._choices: dict[object, int] = {}
        self._groups: dict[object, int] = {}
        self._answer_count = 0
        self._proof_count = 0
        self._incomplete_reads = 0
        self._dfs_counter = 0
        self._runs = 0
        """Trampoline runs under way: try_call/N solves its goal in a run of its own."""
        self._assumed = Assumed()
        """What the evidence forces in every world that matters (``assume``)."""

    # --- public ----------------------------------------------------------------

    def solve(self, goal: Term) -> Answers:
        """Every answer to ``goal`` with its literal in ``self.program``."""
        goal = callable_goal(goal, getattr(goal, "location", None))
        table = self._table(goal, goal.location)
        if table.status is Status.ACTIVE or table.status is Status.EVALUATED or (
                table.status is Status.STALE):
            raise IndirectCallCycleError(
                f"try_call/N over a call of {goal.signature} that is still being evaluated "
                f"(a recursion through try_call/N)", goal.location)
        if table.status is Status.COMPLETE and table.generation != self.db.generation:
            _reset(table)
        if table.status is not Status.COMPLETE:
            self._run(table)
        return self._answer_list(table)

    def assume(self, false_nodes: set[int], true_nodes: set[int]) -> None:
        """Ground from now on as if these nodes had these values (ProbLog's evidence
        propagation): a call's answers that are false are no answers, and true ones
        are certain, so a body fails at its first false goal.  A derivation through
        a false node, or equal to a body of a false atom, adds no body.

        Sound only where every world that is asked about gives the nodes these
        values (worlds of fixed evidence that implies them), and while the
        clauses cannot change (library(assert) could give a false node new
        bodies): so it is skipped for a program that asserts.  The answers of
        the goal that ``solve`` is given stay as found: what a query lists is
        the caller's to decide.

        An answer simplified this way equals the true one only in those worlds,
        so the nodes defined before (among them the evidence's own) get no more
        bodies: their definitions are complete, as every table is between runs.
        """
        if self.db.mutable:
            return
        bodies = self.program.bodies
        self._assumed = Assumed(frozenset(false_nodes), frozenset(true_nodes), frozenset(
            frozenset(body) for atom in false_nodes for body in bodies.get(atom, ()) if body),
            self.program.size)
        for table in self._tables.values():
            table.known = None

    # --- the trampoline ------------------------------------------------------------

    def _table(self, goal: Term, location: Location | None, proofs: bool = False,
               caller: Table | None = None) -> Table:
        """The table of a call; with ``proofs`` the one listing the call's every proof.

        A non-ground call whose answers must be its own (see ``_answer_scope``)
        has a table apart from the same call's where answers share nodes.
        """
        key = variant_key(goal)
        if proofs:
            key = ("$proofs", key)
        scoped = not goal.ground and (
            (caller is not None and caller.scope is not None) or self._tests_instantiation(goal))
        if scoped:
            key = ("$scoped", key)
        table = self._tables.get(key)
        if table is None:
            table = self._tables[key] = Table(
                rename(goal, {}), location, scope=key if scoped else None,
                proofs=[] if proofs else None)
        return table

    def _tests_instantiation(self, goal: Term) -> bool:
        """Whether the call's answers depend on how instantiated it is (var/1, ==/2 ...).

        Such a call keeps its own answers, and so do the non-ground calls it
        makes, all the way down: a caller that tests instantiation tells the
        answer ``p(a, B)`` from its instance ``p(a, a)``, which the shared node
        of ``p(a, a)`` would not (``doorlog.grounding.analysis``).
        """
        if self._sensitive is None or self._sensitive[0] != self.db.generation:
            self._sensitive = (self.db.generation, sensitive_predicates(self.db))
        signature = (goal.functor, goal.arity)
        if signature in CONTROL or builtin_for(goal, self.db) is not None:
            return goal_is_sensitive(goal, self._sensitive[1])
        return goal.key in self._sensitive[1]

    def _run(self, root: Table) -> None:
        stack: list[Frame] = []
        tarjan: list[Table] = []
        self._runs += 1
        try:
            self._trampoline(root, stack, tarjan)
        except BaseException:
            for table in tarjan:  # left half-evaluated: evaluate them afresh if called again
                _reset(table)
            raise
        finally:
            self._runs -= 1

    def _trampoline(self, root: Table, stack: list[Frame], tarjan: list[Table]) -> None:
        self._push(root, Mode.CALL, None, stack, tarjan)
        reply = None
        while stack:
            frame = stack[-1]
            try:
                request = frame.steps.send(reply)
            except StopIteration:
                reply = self._finish(frame, stack, tarjan)
                continue
            except RecursionError:
                raise GroundingLimitError(
                    f"A clause body of {frame.table.goal.signature} nests control "
                    "constructs (if-then-else, bracketed disjunctions) too deeply",
                    frame.table.location) from None
            goal, mode, site = request
            reply = self._serve(goal, mode, site, frame, stack, tarjan)
            if reply is _PUSHED:
                reply = None

    def _push(self, table: Table, mode: Mode, site: Location | None, stack: list[Frame],
              tarjan: list[Table]) -> None:
        if len(stack) >= self.limits.max_depth:
            raise GroundingLimitError(
                f"Grounding exceeded the depth limit of {self.limits.max_depth} nested calls "
                f"in {table.goal.signature} (calls such as {format_brief(table.goal)} never "
                f"end){_RAISE.format('max_depth', 'max-depth')}", table.location)
        table.status = Status.ACTIVE
        table.run = self._runs
        if table.proofs is not None:
            table.proofs.clear()  # a table is pushed again to re-evaluate it
        table.index = table.low = self._dfs_counter
        self._dfs_counter += 1
        tarjan.append(table)
        stack.append(Frame(table, self._evaluate(table), mode, site,
                           self._answer_count, self._incomplete_reads))

    def _serve(self, goal: Term, mode: Mode, site, frame: Frame, stack, tarjan):
        """Answer a request for the answers of ``goal``, or push its table."""
        caller = frame.table
        table = self._table(goal, goal.location, mode in PROOF_MODES, caller)
        status = table.status
        if mode is Mode.PROOFS and (status is Status.ACTIVE or status is Status.EVALUATED):
            # The proofs of a goal within its own proofs would never end: in a
            # recursion, as in ProbLog's cycles, a call's proofs are its answers.
            mode, table = Mode.CALL, self._table(goal, goal.location, caller=caller)
            status = table.status
        if status is Status.COMPLETE and table.generation != self.db.generation:
            _reset(table)  # clauses were asserted or retracted since: evaluate it again
            status = table.status
        if status is Status.COMPLETE:
            return self._read(table)
        if status is Status.ACTIVE or status is Status.EVALUATED:
            if table.run != self._runs:
                raise IndirectCallCycleError(
                    f"try_call/N over a call of {goal.signature} that is still being "
                    f"evaluated (a recursion through try_call/N)", site or goal.location)
            if mode is not Mode.CALL:
                raise self._cycle_error(mode, table, goal, site, stack)
            caller.low = min(caller.low, table.index)
            self._incomplete_reads += 1
            return self._read(table)
        self._push(table, mode, site, stack, tarjan)
        return _PUSHED

    def _finish(self, frame: Frame, stack: list[Frame], tarjan: list[Table]):
        """A table finished one pass over its clauses: hand its answers back or re-run."""
        table = frame.table
        if table.low < table.index:
            table.status = Status.EVALUATED
            stack.pop()
            if frame.mode in COMPLETE_MODES:
                raise self._cycle_error(frame.mode, table, table.goal, frame.site, stack)
            caller = stack[-1].table
            caller.low = min(caller.low, table.low)
            return self._read(table)
        changed = self._answer_count != frame.answers_at_start
        recursive = self._incomplete_reads != frame.reads_at_start
        if changed and recursive:
            self._rerun(frame, tarjan)
            return None
        while True:
            member = tarjan.pop()
            member.status = Status.COMPLETE
            member.generation = self.db.generation
            if member is table:
                break
        stack.pop()
        return self._read(table)

    def _rerun(self, frame: Frame, tarjan: list[Table]) -> None:
        table = frame.table
        frame.passes += 1
        if frame.passes > self.limits.max_passes:
            raise GroundingLimitError(
                f"Grounding of {table.goal.signature} did not reach a fixpoint in "
                f"{self.limits.max_passes} passes: its answers keep growing, as in "
                f"{format_brief(self._example_answer(table))}, so the program may have no "
                f"finite grounding{_RAISE.format('max_passes', 'max-passes')}",
                table.location)
        while tarjan[-1] is not table:
            tarjan.pop().status = Status.STALE
        if table.proofs is not None:
            table.proofs.clear()
        frame.answers_at_start = self._answer_count
        frame.reads_at_start = self._incomplete_reads
        frame.steps = self._evaluate(table)

    def _example_answer(self, table: Table) -> Term_:
        answers = list(table.answers.values())
        return answers[-1][0] if answers else table.goal

    def _cycle_error(self, mode: Mode, table: Table, goal: Term, site, stack: list[Frame]):
        """A negation or findall/3 whose goal depends on the caller itself."""
        names = [str(f.table.goal) for f in stack if f.table.index >= table.low]
        cycle = " -> ".join(names + [str(goal)])
        location = site or goal.location or table.location
        if mode is Mode.NEGATION:
            return NegativeCycle(f"Negative cycle detected: {goal} depends on its own "
                                 f"negation ({cycle})", location)
        return IndirectCallCycleError(f"Indirect cycle detected (passing through "
                                      f"{mode.value}): {cycle}", location)

    def _answer_list(self, table: Table) -> Answers:
        if table.final is not None:
            return table.final
        if table.proofs is not None:
            if table.status is Status.COMPLETE:
                table.final = table.proofs
            return list(table.proofs)
        certain = self.program.is_certain
        answers = [(term, CERTAIN if certain(node) else node)
                   for term, node in table.answers.values()]
        if table.status is Status.COMPLETE:
            # Final answers stand for the literal they wrap, if just one: so the
            # wrappers of b(2) from the calls b(X) and b(2) meet as one literal,
            # and b(X), \+ b(2) is seen to be a contradiction for X = 2.
            simplest = self.program.simplest_literal
            answers = [(term, simplest(lit) if lit else CERTAIN) for term, lit in answers]
            table.final = answers
        return answers

    def _read(self, table: Table) -> Answers:
        """A table's answers as a caller reads them, under the assumed values."""
        if not self._assumed:
            return self._answer_list(table)
        if table.known is not None:
            return table.known
        bodies, value = self.program.bodies, self._assumed.value
        answers = []
        for term, lit in self._answer_list(table):
            if lit:
                known = (lit < 0) if not bodies.get(abs(lit), True) else value(lit)  # no body
                if known is False:
                    continue
                if known:
                    lit = CERTAIN
            answers.append((term, lit))
        if table.final is not None:
            table.known = answers
        return answers

    # --- evaluating one table --------------------------------------------------------

    def _evaluate(self, table: Table):
        goal = table.goal
        calls = Mode.CALL if table.proofs is None else Mode.PROOFS
        if (goal.functor, goal.arity) in CONTROL or builtin_for(goal, self.db):
            for bindings, lits in (yield from self._solve_goal(goal, calls)):
                self._add_answer(table, substitute(goal, bindings), lits)
            return
        for clause in self.db.matching(goal):
            # A clause's variables are not renamed: each use binds them in its own
            # dict, the goal's variables are fresh (see ``_table``), and answers that
            # keep variables are renamed where they are read (``_match_answers``).
            bindings: Bindings = {}
            if not unify(clause.head, goal, bindings):
                continue
            for solution, lits in (yield from self._solve_conj(clause.goals, bindings, calls)):
                answer = substitute(goal, solution)
                if clause.kind is not Kind.RULE:
                    choice = self._choice(clause, answer, substitute(clause.probability, solution),
                                          substitute(clause.key, solution),
                                          substitute(clause.heads_key, solution)
                                          if clause.kind is Kind.AD else TRUE, table.location)
                    self.program.add_rule_body(choice, lits)
                    lits = (*lits, choice)
                self._add_answer(table, answer, lits)

    def _add_answer(self, table: Table, answer: Term_, lits: Literals) -> None:
        if len(lits) > 1:
            lits = tuple(dict.fromkeys(lits))
            if any(-lit in lits for lit in lits):
                return  # x and not x: this derivation holds in no world
        refuted = bool(self._assumed) and self._assumed.refutes(lits)
        if table.proofs is not None:
            if not refuted:
                self._add_proof(table, answer, lits)
            return
        key = answer if is_ground(answer) else variant_key(answer)
        if table.scope is not None:
            key = ("$answer", table.scope, key)
        node = self.program.atom_node(key)
        revived = False
        if not refuted and node > self._assumed.settled:
            # An answer of refuted derivations only is listed (a query shows it, at
            # 0) but read as none, having no body; its first real body is news.
            revived = key in table.answers and not self.program.bodies[node]
            self.program.add_body(node, lits)
        if revived:
            self._answer_count += 1
        elif key not in table.answers:
            table.answers[key] = (answer, node)
            self._answer_count += 1
            if self._answer_count > self.limits.max_answers:
                raise GroundingLimitError(
                    f"Grounding exceeded {self.limits.max_answers} answers (last in "
                    f"{table.goal.signature}: {format_brief(answer)})"
                    f"{_RAISE.format('max_answers', 'max-answers')}", table.location)

    def _add_proof(self, table: Table, answer: Term_, lits: Literals) -> None:
        """One more proof of a findall/3 goal, true when all its literals are."""
        if len(lits) > 1:
            literal = self.program.atom_node(("$and", lits))
            self.program.add_body(literal, lits)
        else:
            literal = lits[0] if lits else 0
        table.proofs.append((answer, literal))
        self._proof_count += 1
        if self._proof_count > self.limits.max_answers:
            raise GroundingLimitError(
                f"Grounding exceeded {self.limits.max_answers} proofs of findall/3 goals "
                f"(last in {table.goal.signature}: {format_brief(answer)})"
                f"{_RAISE.format('max_answers', 'max-answers')}", table.location)

    def _choice(self, clause: Clause, answer: Term_, prob: Term_, key_vars: Term,
                heads: Term, location: Location | None) -> int:
        """The choice node of a probabilistic clause's ground instance."""
        if not (is_ground(answer) and is_ground(heads)):
            raise NonGroundProbabilisticClause(
                "Encountered a non-ground probabilistic clause", location or clause.location)
        instance = answer if clause.kind is Kind.FACT else key_vars
        if not is_ground(instance):  # a variable local to a negation stays open
            instance = variant_key(instance)
        if clause.kind is Kind.AD:
            group_key = (clause.group, instance)
            key = (group_key, clause.head_position)
        else:
            group_key, key = None, (clause.index, instance)
        node = self._choices.get(key)
        if node is None:
            parameter = self._parameter(prob, clause, location)
            probability = self._probability(prob, clause, parameter)
            group = None
            if group_key is not None:
                group = self._groups.get(group_key)
                if group is None:
                    group = self._groups[group_key] = self.program.new_group(clause.location)
            label = answer if clause.kind is not Kind.PRULE else Term("$choice", (answer,))
            node = self._choices[key] = self.program.add_choice(probability, label, group,
                                                               clause, parameter)
        return node

    @staticmethod
    def _parameter(prob: Term_, clause: Clause, location: Location | None) -> Hashable | None:
        """The learnable parameter of an instance: its listed variables must be bound."""
        if not is_learnable(prob):
            return None
        assert type(prob) is Term
        if not all(is_ground(arg) for arg in prob.args[1:]):
            raise NonGroundProbabilisticClause(
                f"Encountered a non-ground learnable parameter {prob}",
                location or clause.location)
        return parameter_key(clause, prob)

    def _probability(self, prob: Term_, clause: Clause, parameter: Hashable | None) -> float:
        if self.decisions and is_decision(prob):
            return DECISION
        if parameter is not None:
            assert type(prob) is Term
            value = self.learnable.get(parameter)
            if value is not None:
                return value
            prob = prob.args[0]
            if type(prob) is Var:
                raise InvalidValue(
                    f"A probability is missing: t(_) in {clause.head.signature} is a "
                    "learnable parameter; learn it first (doorlog learn) or write t(0.5)",
                    clause.location)
        value = evaluate(prob, clause.location)
        if not 0.0 <= value <= 1.0:
            raise InvalidValue(f"Not a valid probability: '{value}' (must be in [0, 1])",
                               clause.location)
        return float(value)

    def literal(self, atom: Term_) -> int | None:
        """The literal of a ground atom (``0`` if certain), or None if it has no proof."""
        if type(atom) is Term:
            self.check_defined(atom)
        answers = self.solve(atom)
        return answers[0][1] if answers else None

    def check_defined(self, goal: Term) -> None:
        """Calling a predicate without any clause is an error (ProbLog's UnknownClause),
        or a failure after ``:- unknown(fail).``."""
        if (goal.functor, goal.arity) not in CONTROL and goal.key not in self.db and (
                builtin_for(goal, self.db) is None) and not self.db.unknown_fails:
            raise UnknownClause(f"No clauses found for '{goal.signature}'", goal.location)

def _reset(table: Table) -> None:
    table.status = Status.NEW
    table.answers.clear()
    table.final = None
    table.known = None
    if table.proofs is not None:
        table.proofs.clear()


__all__ = ["Grounder", "Subquery"]
