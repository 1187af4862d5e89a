"""Which variable orders to try, under which node budgets, before a circuit is kept.

A BDD's size can differ a thousandfold between variable orders (see
:mod:`.orders`), and no order is best everywhere.  A failed attempt costs up
to its budget in work, so the portfolio is shaped by how often a circuit is
used:

- a plain query (:data:`PLAIN`) is evaluated once: it gets the order that
  compiles every benchmark family best, with no budget, so it never pays
  for a failed attempt;
- a circuit with observed atoms (learning, batched queries: :data:`PROBES`)
  is evaluated many times: every order first gets a small budget, since the
  right one can be a thousand times smaller (noisy-ors of shared causes are
  small in discovery or zipper order and huge deepest-first);
- an order that suited a similar formula (``prefer``) is tried first, under
  :data:`PREFERRED_BUDGET`.

Compilers whose size does not depend on the order (``order_sensitive`` false,
as for the d-DNNF compiler, which picks its own branching) get only the last
plain attempt.

The last attempt is bounded only by the portfolio's ``budget``
(:data:`NODE_BUDGET` nodes).  A BDD that blows up under every order can be a
small d-DNNF, and the other way round, so the compilers take turns in rounds
of growing limits:

1. the chosen compiler builds up to its ``quick_budget`` (what it builds in
   about a second);
2. there it is paused, and each other compiler builds, from scratch, up to
   its own quick budget; the first that finishes is the answer;
3. otherwise the chosen compiler goes on where it was paused (nothing is
   rebuilt) up to four times its limit, then the others get twice theirs,
   and so on; limits stop growing at ``budget``;
4. past ``budget`` for all of them the compilation stops with
   :class:`~doorlog.errors.CompileLimitError`, which names the budget and how
   to raise it.

The chosen compiler (the user's, or the BDD, which compiles every benchmark
family best) keeps the larger share: by the time it has built ``4**k`` quick
budgets, a restarted other compiler has built about ``2 * 2**k`` of its own,
so a big formula the chosen one handles pays little for the other's tries
(equal doubling slowed the default BDD on the grid family: benchmarks/README.md,
"Sixth session"), and a formula only the other handles is answered once its
limit is reached, at a cost that grows with the square of what it needs,
bounded by ``budget`` (one quick try of the other was not enough:
tools/fuzz/BUGS.md B25).  A blow-up ends in an answer or in a clean error,
never in swapping.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

from doorlog.compilation.translate import formula_for
from doorlog.errors import CompileLimitError, InvalidArgument
from doorlog.grounding.ground_program import GroundProgram
from doorlog.kc.circuit import Circuit, NodeLimitExceeded, compiler, compilers
from doorlog.kc.formula import Body, Formula


class Attempt(NamedTuple):
    """One compilation attempt: a variable order, and a node budget (None: no limit)."""

    order: str
    node_limit: int | None = None


PROBE_BUDGET = 50_000
"""Nodes each order may build while probing: far above the circuits that suit
learning, far below what a wrong order builds."""

PREFERRED_BUDGET = 300_000
"""Nodes the order that suited a similar formula may build before the probes run."""

NODE_BUDGET = 4_000_000
"""Nodes each compiler's last attempt may build: ten times the biggest circuit of
the benchmark families, a few GB below the machine's memory."""


PLAIN: tuple[Attempt, ...] = (Attempt("deepest"),)
"""The attempts for a circuit evaluated once."""

PROBES: tuple[Attempt, ...] = (Attempt("deepest", PROBE_BUDGET),
                               Attempt("discovery", PROBE_BUDGET),
                               Attempt("zipper", PROBE_BUDGET)) + PLAIN
"""The attempts for a circuit with observed atoms, evaluated many times."""


class Portfolio(NamedTuple):
    """The attempts for each kind of circuit (see the module docstring).

    Invariant, checked on use: the last attempt of ``plain`` and of
    ``probes`` has no node limit of its own: it is bounded by ``budget``
    (None: unbounded), so every compilation ends with a circuit or with
    :class:`~doorlog.errors.CompileLimitError`.
    Attempts and portfolios are immutable NamedTuples (cheap to define at
    start-up, see :mod:`.translate`); ``DEFAULT_PORTFOLIO._replace(...)``
    gives a variant.
    """

    plain: tuple[Attempt, ...] = PLAIN
    probes: tuple[Attempt, ...] = PROBES
    preferred_budget: int = PREFERRED_BUDGET
    budget: int | None = NODE_BUDGET

    def attempts(self, circuit: type[Circuit], observed: bool,
                 prefer: str | None = None) -> tuple[Attempt, ...]:
        """The attempts, in order, for a circuit class (with observed atoms or not)."""
        for name, attempts in (("plain", self.plain), ("probes", self.probes)):
            if not attempts or attempts[-1].node_limit is not None:
                raise InvalidArgument(f"The last of the {name} attempts must have no node limit")
        if not circuit.order_sensitive:
            return self.plain[-1:]
        preferred = (Attempt(prefer, self.preferred_budget),) if prefer else ()
        return preferred + (self.probes if observed else self.plain)

    def _within(self, nodes: int) -> int | None:
        """``nodes``, or ``budget`` if that is smaller."""
        return nodes if self.budget is None else min(nodes, self.budget)

    def compile(self, program: GroundProgram, nodes: list[int], roots: dict[str, Body],
                knowledge: str, observed: Sequence[int] = (),
                prefer: str | None = None, kept: Sequence[int] = ()) -> Circuit:
        """Compile the formula of ``nodes``, trying the attempts until one fits its budget.

        The circuit's ``order`` says which order it was built in, its class
        which compiler built it (another than ``knowledge`` when that one found
        the formula hard: see the module docstring).
        """
        def formula(order: str) -> Formula:
            return formula_for(program, nodes, roots, order, observed, kept)

        circuit = compiler(knowledge)
        *budgeted, last = self.attempts(circuit, bool(observed), prefer)
        for attempt in budgeted:
            try:
                return circuit(formula(attempt.order), attempt.node_limit)
            except NodeLimitExceeded:
                continue
        others = [name for name in compilers() if name != knowledge]

        def build(name: str, node_limit: int | None) -> Circuit:
            other = compiler(name)   # imported only now: d-DNNF's CNF needs numpy
            return other(formula(self.attempts(other, bool(observed))[-1].order), node_limit)

        turns = _Turns(self, circuit, list(others), build)
        try:
            return circuit(formula(last.order), turns.limit(circuit), turns.take)
        except _Answered as answered:
            return answered.circuit
        except NodeLimitExceeded:
            pass
        for name in turns.waiting:
            try:
                return build(name, self.budget)
            except NodeLimitExceeded:
                continue
        tried = [knowledge, *others]
        raise CompileLimitError(
            f"Compiling {len(nodes):,} ground nodes built more than {self.budget:,} circuit "
            f"nodes with {' and with '.join(tried)}; raise the budget with "
            f"--node-budget N (Python: Portfolio(budget=N), None for no limit)")


class _Answered(Exception):
    """Unwinds a paused compilation: another compiler finished in its turn."""

    def __init__(self, circuit: Circuit):
        super().__init__()
        self.circuit = circuit


class _Turns:
    """The rounds of the compilers' turns (see the module docstring).

    In round ``k`` the chosen compiler may build ``quick_budget * 4**k``
    nodes, each other ``quick_budget * 2**k`` (at most the portfolio's
    ``budget``).  The chosen compiler keeps its work between rounds; the
    others, run while it is paused, start afresh each round.  ``waiting``
    holds the others not yet tried at the full budget.
    """

    def __init__(self, portfolio: Portfolio, chosen: type[Circuit], others: list[str],
                 build: Callable[[str, int | None], Circuit]):
        self.portfolio = portfolio
        self.chosen = chosen
        self.waiting = others
        self.build = build
        self.round = 0

    def limit(self, circuit: type[Circuit]) -> int | None:
        """The node limit of ``circuit`` in this round."""
        growth = 2 * self.round if circuit is self.chosen else self.round
        return self.portfolio._within(circuit.quick_budget << growth)

    def take(self, reached: int) -> int | None:
        """The chosen compiler's ``on_limit``: the others' turn, then its next limit.

        Raises :class:`_Answered` with the first other circuit that fits its
        limit; returns ``reached`` (stop) once the chosen compiler is at the budget.
        """
        for name in list(self.waiting):
            limit = self.limit(compiler(name))
            try:
                raise _Answered(self.build(name, limit))
            except NodeLimitExceeded:
                if limit == self.portfolio.budget:
                    self.waiting.remove(name)
        if reached == self.portfolio.budget:
            return reached
        self.round += 1
        return self.limit(self.chosen)


DEFAULT_PORTFOLIO = Portfolio()
