"""Exhaustive DPLL over a CNF that records its search as a d-DNNF (Dsharp / c2d style).

Each *component* (a connected set of unsatisfied clauses over unassigned
variables) is compiled to a decision ``(x & F|x) | (-x & F|-x)``; after a
decision and unit propagation the component falls apart into independent
components, compiled separately and conjoined (decomposability).  Results are
cached under the exact residual clauses: the sorted ids of the component's
clauses and its sorted variables, which together determine every residual
literal (a clause of the component keeps exactly its literals over the
component's variables, the others being false), packed into bytes (half
the memory of tuples).  The cache outlives one root, so roots sharing
sub-problems share nodes.

The circuit mentions only the formula's own variables.  A propagated
auxiliary literal becomes true, and a decision on an auxiliary variable keeps
its two branches disjoint because every auxiliary variable is a function of
the formula's variables (see :mod:`doorlog.kc.ddnnf.cnf`): two models of a
reachable sub-problem that agree on the formula's variables but not on an
auxiliary one would extend to two such models of the whole CNF.  For the same
reason no auxiliary variable is ever free in a satisfiable branch.  Formula
variables of a component that become free (in no clause left) are smoothed
with ``x | -x``.

Branching heuristic, chosen on the benchmark families (grids, noisy-or
ladders, social networks, Naive Bayes) and on long chains:

- Jeroslow-Wang over the component's residual clauses (a variable scores
  ``2 ** -length`` per clause it is in), formula and auxiliary variables
  alike, ties to the highest index (nearest the roots: gates are numbered
  after the formula's variables, bottom-up, and the formula numbers its own
  variables deepest first).  Short clauses are where propagation happens, and
  deciding a gate (an atom, a body) cuts a Tseitin encoding like a cut of the
  program.  It beat plain occurrence counts, "formula variables first" (which
  settles the gates by propagation but cuts nothing) and a static min-degree
  elimination order (c2d-like) on those families.
- Long components (the variables' breadth-first positions, from a peripheral
  variable of the root's clauses, span ``SPAN_MIN`` or more) are cut in the
  middle instead: the variable nearest the median position, or nearest the
  position of the decision just made when the component still spans it, so
  that a cut (one rung of a ladder) is completed before moving on.  Peeling a
  chain from one end costs a scan of the rest per decision (quadratic);
  halving it is near-linear.

Both scores are read off the component analysis; VSADS-style activity would
need clause learning.

The search runs on an explicit stack of generators (one per component under
construction), so depth is bounded by memory, not by Python's recursion limit.

A node limit bounds the search's size: its NNF nodes plus its work, counted
as one node per ``CLAUSES_PER_NODE`` clauses analysed (the component analysis
is most of the search's time, and over a CNF of many clauses a node can cost
thousands of them, so nodes alone bound neither time nor memory).
"""

from __future__ import annotations

from array import array
from collections.abc import Generator, Iterable
from typing import Any

from doorlog.kc.circuit import NodeLimitExceeded, OnLimit
from doorlog.kc.ddnnf.cnf import CNF
from doorlog.kc.nnf import NNF

Component = tuple[bytes, list[int], list[int], int]
"""A component: (cache key, clause ids, variables, branching variable)."""
Search = Generator[Component, int, int]
"""A search step: yields the components it needs, is sent their nodes, returns its node."""

JW_SHIFT = 24
"""A clause of ``k`` residual literals adds ``2 ** (JW_SHIFT - k)`` (0 past the shift)."""
CLAUSES_PER_NODE = 32
"""Clauses analysed that count as one node against a node limit: what the
analysis looks at for a node of the benchmark families' circuits."""
SPAN_MIN = 16
"""Components whose positions span this much are cut in the middle (see above);
the default of :class:`DPLLCompiler`'s ``span_min``."""


class DPLLCompiler:
    """Compiles roots of one CNF into one shared NNF, with one component cache."""

    def __init__(self, cnf: CNF, nnf: NNF, node_limit: int | None = None,
                 on_limit: OnLimit | None = None, span_min: int = SPAN_MIN):
        self.cnf = cnf
        self.nnf = nnf
        self.node_limit = node_limit
        self.on_limit = on_limit
        self.span_min = span_min
        lit_count = 2 * cnf.var_count
        self.truth = [False] * lit_count
        """Per literal, whether it is assigned true."""
        self.trail: list[int] = []
        self.clauses = cnf.clauses
        self.implications: list[list[int]] = []
        """Per literal, what the binary clauses in use imply once it is true."""
        self.occurrences: list[list[int]] = []
        """Per literal, the longer clauses in use that contain it."""
        self.var_occurrences: list[list[int]] = []
        self.position: list[int] = []
        """Per variable, its breadth-first distance from a peripheral variable."""
        self._in_use: tuple[int, ...] | None = None
        inputs = cnf.input_count
        self.lit_nodes = [nnf.literal(lit >> 1, not lit & 1) for lit in range(2 * inputs)]
        self.smooth_nodes = [nnf.disjoin([self.lit_nodes[2 * v], self.lit_nodes[2 * v + 1]])
                             for v in range(inputs)]
        self.cache: dict[bytes, int] = {}
        longest = max((len(c) for c in cnf.clauses), default=0)
        self.jw = [1 << max(0, JW_SHIFT - k) if k <= JW_SHIFT else 0 for k in range(longest + 1)]
        self.stamp = 0
        self.clause_mark = [0] * len(cnf.clauses)
        self.free_of: list[list[int]] = [[] for _ in cnf.clauses]
        """Per clause, its unassigned variables as of the latest analysis that saw it."""
        self.var_mark = [0] * cnf.var_count
        self.analysed = 0
        """Clauses the component analyses have looked at (see ``CLAUSES_PER_NODE``)."""

    def compile(self, assumptions: list[int] | None) -> int:
        """The NNF node of the CNF under ``assumptions`` (None: false)."""
        if assumptions is None or self.cnf.unsatisfiable:
            return self.nnf.false
        clauses = self.cnf.clauses_for(assumptions)
        self._use(clauses)
        stack = [self._branch(self.cnf.units + assumptions, clauses,
                              range(self.cnf.input_count))]
        value: Any = None  # None starts a fresh step; a node resumes a waiting one
        while stack:
            try:
                component = stack[-1].send(value)
            except StopIteration as done:
                stack.pop()
                value = done.value
                continue
            stack.append(self._component(component))
            value = None
        assert isinstance(value, int)  # the root's step returned its node
        return value

    def _use(self, clause_ids: list[int]) -> None:
        """Propagate over these clauses only (see :meth:`CNF.clauses_for`)."""
        if tuple(clause_ids) == self._in_use:
            return
        self._in_use = tuple(clause_ids)
        lit_count = 2 * self.cnf.var_count
        implications: list[list[int]] = [[] for _ in range(lit_count)]
        occurrences: list[list[int]] = [[] for _ in range(lit_count)]
        var_occurrences: list[list[int]] = [[] for _ in range(self.cnf.var_count)]
        self.implications, self.occurrences = implications, occurrences
        self.var_occurrences = var_occurrences
        for cid in clause_ids:
            clause = self.clauses[cid]
            for lit in clause:
                var_occurrences[lit >> 1].append(cid)
            if len(clause) == 2:
                a, b = clause
                implications[a ^ 1].append(b)
                implications[b ^ 1].append(a)
            else:
                for lit in clause:
                    occurrences[lit].append(cid)
        self.position = self._positions()

    def _positions(self) -> list[int]:
        """Breadth-first distances from a far variable of each connected part.

        The far variable is the last one a first search from any variable
        reaches (a pseudo-peripheral variable): from there, the positions
        run along the part's longest extent.
        """
        var_count = self.cnf.var_count
        position = [-1] * var_count
        scratch = [-1] * var_count
        for var in range(var_count):
            if position[var] < 0 and self.var_occurrences[var]:
                reached = self._breadth_first(var, scratch)
                self._breadth_first(reached[-1], position)
        return position

    def _breadth_first(self, start: int, distance: list[int]) -> list[int]:
        """Fill ``distance`` from ``start`` over shared clauses; the variables in order."""
        clauses, var_occurrences = self.clauses, self.var_occurrences
        distance[start] = 0
        order = [start]
        for var in order:
            following = distance[var] + 1
            for cid in var_occurrences[var]:
                for lit in clauses[cid]:
                    other = lit >> 1
                    if distance[other] < 0:
                        distance[other] = following
                        order.append(other)
        return order

    # --- search --------------------------------------------------------------------

    def _component(self, component: Component) -> Search:
        """Generator: the decision node of one component, cached under its key."""
        key, clauses, variables, var = component
        high = yield from self._branch([2 * var], clauses, variables)
        low = yield from self._branch([2 * var + 1], clauses, variables)
        node = self.nnf.disjoin([high, low])
        self.cache[key] = node
        if self.node_limit is not None and self._size() > self.node_limit:
            self._raise_limit(self.node_limit)
        return node

    def _size(self) -> int:
        """What a node limit bounds: the nodes, and the work as nodes."""
        return len(self.nnf) + self.analysed // CLAUSES_PER_NODE

    def _raise_limit(self, limit: int) -> None:
        """The search grew past ``limit``: go on under the higher limit ``on_limit`` gives
        (asked again at the next component if the search is still past it)."""
        raised = limit if self.on_limit is None else self.on_limit(limit)
        if raised is not None and raised <= limit:
            raise NodeLimitExceeded(f"d-DNNF grew past {limit} nodes")
        self.node_limit = raised

    def _branch(self, lits: list[int], clauses: list[int], variables: Iterable[int]) -> Search:
        """Generator: assume ``lits``, propagate, conjoin the sub-components' nodes.

        Yields each sub-component missing from the cache and is sent its node.
        """
        start = len(self.trail)
        false = self.nnf.false
        if not self._assume(lits, start):
            self._undo(start)
            return false
        cut = self.position[lits[0] >> 1] if len(lits) == 1 else -1
        components, free = self._analyse(clauses, variables, cut)
        inputs = self.cnf.input_count
        lit_nodes, smooth_nodes = self.lit_nodes, self.smooth_nodes
        children = [lit_nodes[lit] for lit in self.trail[start:] if lit >> 1 < inputs]
        children += [smooth_nodes[var] for var in free]
        cache = self.cache
        for component in components:
            node = cache.get(component[0])
            if node is None:
                node = yield component
            if node == false:
                self._undo(start)
                return false
            children.append(node)
        self._undo(start)
        return self.nnf.conjoin(children)

    # --- propagation ---------------------------------------------------------------

    def _assume(self, lits: list[int], start: int) -> bool:
        truth, trail = self.truth, self.trail
        for lit in lits:
            if truth[lit ^ 1]:
                return False
            if not truth[lit]:
                truth[lit] = True
                trail.append(lit)
        return self._propagate(start)

    def _propagate(self, head: int) -> bool:
        """Unit propagation of the trail from ``head``; False on a conflict."""
        truth, trail = self.truth, self.trail
        implications, occurrences, clauses = self.implications, self.occurrences, self.clauses
        while head < len(trail):
            lit = trail[head]
            head += 1
            for implied in implications[lit]:
                if not truth[implied]:
                    if truth[implied ^ 1]:
                        return False
                    truth[implied] = True
                    trail.append(implied)
            for cid in occurrences[lit ^ 1]:
                unit = -1
                for other in clauses[cid]:
                    if truth[other]:
                        break
                    if not truth[other ^ 1]:
                        if unit >= 0:
                            break
                        unit = other
                else:
                    if unit < 0:
                        return False
                    truth[unit] = True
                    trail.append(unit)
        return True

    def _undo(self, start: int) -> None:
        truth, trail = self.truth, self.trail
        for lit in trail[start:]:
            truth[lit] = False
        del trail[start:]

    # --- components ----------------------------------------------------------------

    def _analyse(self, clauses: list[int], variables: Iterable[int],
                 cut: int) -> tuple[list[Component], list[int]]:
        """The components of the unsatisfied ``clauses``, and the free formula variables.

        A component is ``(key, clause ids, variables, branching variable)``;
        ``cut`` is the position of the decision just made (-1: none).
        Clauses are marked with this analysis' stamp (active) or its negation
        (taken into a component), so no per-analysis dict or set is built.
        """
        truth, all_clauses, free_of = self.truth, self.clauses, self.free_of
        self.analysed += len(clauses)
        self.stamp += 1
        stamp = self.stamp
        mark = self.clause_mark
        active = []
        for cid in clauses:
            free_vars = []
            for lit in all_clauses[cid]:
                if truth[lit]:
                    break
                if not truth[lit ^ 1]:
                    free_vars.append(lit >> 1)
            else:
                mark[cid] = stamp
                free_of[cid] = free_vars
                active.append(cid)
        components = [self._collect(first, stamp, cut) for first in active
                      if mark[first] == stamp]
        inputs, var_mark = self.cnf.input_count, self.var_mark
        free = [var for var in variables if var < inputs and var_mark[var] != stamp
                and not truth[2 * var] and not truth[2 * var + 1]]
        return components, free

    def _collect(self, first: int, stamp: int, cut: int) -> Component:
        """The component of active clause ``first``, by search over shared variables."""
        mark, free_of, var_mark = self.clause_mark, self.free_of, self.var_mark
        var_occurrences, jw = self.var_occurrences, self.jw
        taken = -stamp
        mark[first] = taken
        component_clauses = [first]
        component_vars = []
        stack = []
        for var in free_of[first]:
            var_mark[var] = stamp
            stack.append(var)
        best, best_score = -1, -1
        scores = []
        while stack:
            var = stack.pop()
            component_vars.append(var)
            score = 0
            for cid in var_occurrences[var]:
                m = mark[cid]
                if m == stamp:
                    mark[cid] = taken
                    component_clauses.append(cid)
                    free_vars = free_of[cid]
                    score += jw[len(free_vars)]
                    for other in free_vars:
                        if var_mark[other] != stamp:
                            var_mark[other] = stamp
                            stack.append(other)
                elif m == taken:
                    score += jw[len(free_of[cid])]
            if score > best_score or (score == best_score and var > best):
                best, best_score = var, score
            scores.append(score)
        positions = [self.position[var] for var in component_vars]
        low, high = min(positions), max(positions)
        if high - low >= self.span_min:
            best = self._middle(component_vars, positions, scores,
                                cut if low < cut < high else sorted(positions)[len(positions) // 2])
        component_clauses.sort()
        component_vars.sort()
        component_clauses.append(-1)
        key = array("i", component_clauses + component_vars).tobytes()
        component_clauses.pop()
        return key, component_clauses, component_vars, best

    @staticmethod
    def _middle(variables: list[int], positions: list[int], scores: list[int],
                target: int) -> int:
        """The variable nearest position ``target``; ties by score, then index."""
        best, best_key = -1, None
        for var, position, score in zip(variables, positions, scores, strict=True):
            key = (-abs(position - target), score, var)
            if best_key is None or key > best_key:
                best, best_key = var, key
        return best
