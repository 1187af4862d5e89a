"""Compile a (possibly cyclic) formula into BDDs, one unit of atoms at a time.

Built on the standalone BDD package :mod:`doorlog.kc.bdd`.  Atom definitions
are compiled bottom-up, one unit (:func:`compilation_units`: a strongly
connected set of atoms, possibly grown) at a time in dependency order.  An
acyclic atom is the disjunction of its bodies' conjunctions.  A cyclic unit
gets one BDD variable per atom, its definitions become equations over them,
and :mod:`doorlog.kc.fixpoint` solves them for their least solution by
elimination, computing final functions only for the atoms used outside the
unit.  Every
intermediate is an exact least solution of a subsystem, so no iteration of
the consequence operator (TP-compilation, whose iterates are bounded-depth
approximations much bigger than the answers) and no cycle breaking
(ProbLog's exponential step on grids) is needed.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Iterable, Iterator, Sequence
from random import Random
from typing import TypeVar

from doorlog.errors import InvalidArgument
from doorlog.kc import analysis
from doorlog.kc.analysis import Definitions, is_cyclic, strongly_connected_atoms, wrapped_node
from doorlog.kc.bdd import BDD
from doorlog.kc.bdd import NodeLimitExceeded as BDDNodeLimitExceeded
from doorlog.kc.bdd.evaluate import Evaluation, best_paths, max_path, sample_paths
from doorlog.kc.bdd.segments import tiling, tree_size
from doorlog.kc.circuit import Circuit, CircuitSize, NodeLimitExceeded, OnLimit, Weights
from doorlog.kc.fixpoint import least_solution
from doorlog.kc.formula import Body, Formula
from doorlog.kc.nnf import NNF, unknown_root
from doorlog.kc.semiring import LogProbability, MaxProduct, Semiring, literal_values

T = TypeVar("T")


class BDDCircuit(Circuit):
    """One shared BDD manager; a BDD per root conjoined with the constraints."""

    order_sensitive = True
    quick_budget = 200_000   # a second or two of BDD operations

    def __init__(self, formula: Formula, node_limit: int | None = None,
                 on_limit: OnLimit | None = None):
        super().__init__(formula, node_limit, on_limit)
        self.bdd = BDD(node_limit=node_limit, on_limit=on_limit)
        units = compilation_units(formula.definitions)
        self._declare_variables(units)
        self._needed = analysis.used_outside(formula, units)
        self._atoms: dict[int, int] = {}
        try:
            self._compile(units)
        except BDDNodeLimitExceeded as error:
            raise NodeLimitExceeded(str(error)) from None

    def _compile(self, units: list[list[int]]) -> None:
        formula = self.formula
        for unit in units:
            self._compile_unit(unit)
        constraints = self.bdd.conjoin(
            [self._exactly_one(g) for g in formula.groups]
            + [self.bdd.apply_equiv(self.bdd.var(self._level_of[v]), self._literal(lit))
               for v, lit in formula.indicators])
        self.nodes = {name: self.bdd.apply_and(self._conjunction(lits), constraints)
                      for name, lits in formula.roots.items()}

    def _declare_variables(self, units: list[list[int]]) -> None:
        """The formula's variables in order, each atom of a system just above its first choice.

        Only the elimination's intermediate functions mention atom variables
        (never a result).  Placed right above the first choice its own bodies
        test, an atom's variable stays near the part of the functions its
        solution changes, so substituting it is local (at the bottom or at the
        top, they made the benchmark grids and social networks build more
        nodes).  Choices count through wrapper atoms (``stress(X)`` of
        ``0.3::stress(X) :- person(X).``), else every smokers atom fell to
        the bottom.  An atom with no choice of its own goes to the bottom.
        """
        formula = self.formula
        above: dict[int, list[int]] = {}  # formula variable -> atoms placed just above it
        for unit in units:
            if is_cyclic(formula.definitions, unit):
                for atom in unit:
                    above.setdefault(self._first_choice(atom), []).append(atom)
        self._atom_level: dict[int, int] = {}
        self._level_of: list[int] = []
        """The BDD level of each formula variable (increasing)."""

        def add_atom_variables(var: int) -> None:
            for atom in above.get(var, ()):
                self._atom_level[atom] = self.bdd.add_var()

        for var in range(formula.variable_count):
            add_atom_variables(var)
            self._level_of.append(self.bdd.add_var())
        add_atom_variables(formula.variable_count)

    def _first_choice(self, atom: int) -> int:
        """The first formula variable the bodies of ``atom`` test (the variable count if none)."""
        definitions, variable_of = self.formula.definitions, self.formula.variable_of
        own = (variable_of.get(wrapped_node(definitions, abs(lit)))
               for body in definitions[atom] for lit in body)
        return min((var for var in own if var is not None),
                   default=self.formula.variable_count)

    def _level_weights(self, weights: Weights) -> Weights:
        """Weights for every BDD level: atom variables weigh (1, 0), a factor 1."""
        if not self._atom_level:
            return weights
        levels = [(1.0, 0.0)] * self.bdd.num_vars
        for level, weight in zip(self._level_of, weights, strict=True):
            levels[level] = weight
        return levels

    def wmc(self, root: str, weights: Weights | None = None) -> float:
        if root not in self.nodes:
            raise unknown_root(root, self.nodes)
        if weights is not None and len(weights) != self.formula.variable_count:
            raise InvalidArgument(f"Weights for {len(weights)} variables; the formula has "
                                  f"{self.formula.variable_count}")
        return self.bdd.wmc(self.nodes[root], self._level_weights(weights or self.formula.weights))

    # --- evaluation in a semiring, on the BDD itself ---------------------------------

    def evaluate(self, semiring: Semiring[T], weights: Weights | None = None,
                 roots: Sequence[str] | None = None) -> dict[str, T]:
        names = self.roots if roots is None else list(roots)
        nodes = [self._node(name) for name in names]
        ev = self._evaluation(semiring, weights)
        ev.run(nodes)
        return {name: ev.root(node) for name, node in zip(names, nodes, strict=True)}

    def mpe(self, root: str, weights: Weights | None = None) -> tuple[float, list[bool]]:
        """Max-product on the BDD, then the better branch at every node (ties to true)."""
        node = self._node(root)
        ev = self._evaluation(MaxProduct(), weights)
        ev.run([node])
        return ev.root(node), self._variables(max_path(ev, node, self.bdd.num_vars))

    def sample(self, root: str, count: int, rng: Random,
               weights: Weights | None = None) -> list[list[bool]]:
        node = self._node(root)
        ev = self._evaluation(LogProbability(), weights)
        ev.run([node])
        if ev.root(node) == -float("inf"):
            raise InvalidArgument(f"No model to sample: root {root!r} has weighted count 0")
        return [self._variables(path) for path in sample_paths(ev, node, count, rng)]

    def terms(self, root: str, weights: Weights | None = None
              ) -> Iterator[tuple[float, list[tuple[int, bool]]]]:
        """The BDD's paths to true, heaviest first (:func:`best_paths`): ``max`` over
        branches, but a skipped level's factor is its log total weight."""
        node = self._node(root)
        ev = self._evaluation(LogProbability(), weights, plus=MaxProduct().plus)
        variable_at = {level: var for var, level in enumerate(self._level_of)}
        for log_mass, tested in best_paths(ev, node):
            yield log_mass, [(variable_at[level], value) for level, value in tested]

    def _node(self, root: str) -> int:
        if root not in self.nodes:
            raise unknown_root(root, self.nodes)
        return self.nodes[root]

    def _variables(self, levels: list[bool]) -> list[bool]:
        """Values of the formula's variables from values of the BDD levels."""
        return [levels[level] for level in self._level_of]

    def _evaluation(self, semiring: Semiring[T], weights: Weights | None,
                    plus: Callable[[T, T], T] | None = None) -> Evaluation[T]:
        """An evaluation of the BDD's levels: a formula variable's literals valued by
        ``semiring``; an atom level (never in a result) true-valued ``zero``, factor ``one``.
        ``plus`` (``semiring.plus`` by default) combines a node's branches; a skipped
        level's factor is always ``semiring.plus`` of its literals."""
        neg, pos = literal_values(semiring, self.checked_weights(weights))
        n = self.bdd.num_vars
        level_neg, level_pos, factors = [semiring.one] * n, [semiring.zero] * n, [semiring.one] * n
        for var, level in enumerate(self._level_of):
            level_neg[level], level_pos[level] = neg[var], pos[var]
            factors[level] = semiring.plus(neg[var], pos[var])
        return self.bdd.evaluation(level_neg, level_pos, factors, [plus or semiring.plus] * n,
                                   semiring.times, semiring.one, semiring.zero)

    def size(self) -> CircuitSize:
        nodes = self.bdd.node_count(list(self.nodes.values()))
        return CircuitSize(nodes, 2 * nodes)

    def to_dot(self) -> str:
        return self.bdd.to_dot(self.nodes, self.level_names())

    def level_names(self) -> list[str]:
        """Each BDD level's name: its variable's label, or ``atom<node>``.

        Made only when printed: ``str`` of every label cost a third of a
        10,000-link chain's compilation when the levels were declared.
        """
        names = [""] * self.bdd.num_vars
        for level, label in zip(self._level_of, self.formula.labels, strict=True):
            names[level] = str(label)
        for atom, level in self._atom_level.items():
            names[level] = f"atom{atom}"
        return names

    def to_nnf(self) -> tuple[NNF, dict[str, int]]:
        """Decision nodes become ``(¬x ∧ low) ∨ (x ∧ high)``, smoothed over skipped levels."""
        return bdd_to_nnf(self.bdd, self.nodes, self.formula.variable_count, self._level_of)

    # --- compilation -----------------------------------------------------------------

    def _literal(self, lit: int) -> int:
        node = abs(lit)
        var = self.formula.variable_of.get(node)
        if var is not None:
            value = self.bdd.var(self._level_of[var])
        else:
            value = self._atoms.get(node, self.bdd.false)
        return self.bdd.negate(value) if lit < 0 else value

    def _conjunction(self, body: Body) -> int:
        return self.bdd.conjoin([self._literal(lit) for lit in body])

    def _definition(self, atom: int) -> int:
        return self.bdd.disjoin([self._conjunction(b) for b in self.formula.definitions[atom]])

    def _compile_unit(self, unit: list[int]) -> None:
        if not is_cyclic(self.formula.definitions, unit):
            self._atoms[unit[0]] = self._definition(unit[0])
            return
        analysis.check_positive(self.formula.definitions, unit)
        members = set(unit)
        deps: dict[int, set[int]] = {}
        for atom in unit:
            deps[atom] = {lit for body in self.formula.definitions[atom] for lit in body
                          if lit in members}
            self._atoms[atom] = self.bdd.var(self._atom_level[atom])
        equations = {atom: self._definition(atom) for atom in unit}
        self._atoms.update(least_solution(self.bdd, equations, deps, self._atom_level,
                                          members & self._needed))

    def _exactly_one(self, group: list[int]) -> int:
        bdd = self.bdd
        exactly, none_yet = bdd.false, bdd.true
        for var in reversed(group):
            x = bdd.var(self._level_of[var])
            exactly = bdd.ite(x, none_yet, exactly)
            none_yet = bdd.apply_and(bdd.negate(x), none_yet)
        return exactly


# --- units: the order in which atoms are built ------------------------------



def compilation_units(definitions: Definitions) -> list[list[int]]:
    """The strongly connected atom sets in dependency order, cyclic ones grown upwards.

    An acyclic atom that depends, positively and through other such atoms,
    on one cyclic set alone joins that set's system of equations instead of
    being built from its final functions (the disjunctions of those finals
    are what it would cost): only the atoms that later units or the roots
    use need final functions, which the elimination has to substitute back.
    A set that a unit it does not absorb depends on is closed: it is compiled
    before that unit, so it takes no later atom.  Invariant: every unit comes
    after the units its atoms use.
    """
    sccs = strongly_connected_atoms(definitions)
    placed: list[tuple[int, list[int]]] = []  # (position in ``sccs``, unit)
    system_of: dict[int, int] = {}  # a system's atom -> its index in ``systems``
    systems: list[list[int]] = []
    last: list[int] = []  # position of each system's latest atom
    closed: set[int] = set()
    reaches: dict[int, frozenset[int]] = {}  # an atom outside systems -> systems below it
    for position, scc in enumerate(sccs):
        below: set[int] = set()
        negated = False
        for atom in scc:
            for body in definitions[atom]:
                for lit in body:
                    dep = abs(lit)
                    if dep in scc or dep not in definitions:
                        continue
                    found = {system_of[dep]} if dep in system_of else reaches[dep]
                    below |= found
                    negated |= lit < 0 and bool(found)
        cyclic = is_cyclic(definitions, scc)
        if not cyclic and len(below) == 1 and not negated and not below & closed:
            index = below.pop()
            systems[index].append(scc[0])
            system_of[scc[0]] = index
            last[index] = position
            continue
        closed |= below
        if cyclic:
            system_of.update((atom, len(systems)) for atom in scc)
            systems.append(list(scc))
            last.append(position)
        else:
            reaches[scc[0]] = frozenset(below)
            placed.append((position, scc))
    placed += [(last[i], system) for i, system in enumerate(systems)]
    placed.sort(key=lambda item: item[0])
    return [unit for _, unit in placed]


# --- BDD roots as smooth d-DNNF ---------------------------------------------



def bdd_to_nnf(bdd: BDD, roots: dict[str, int], num_vars: int,
               levels: Sequence[int] | None = None) -> tuple[NNF, dict[str, int]]:
    """Smooth d-DNNF of BDD roots over the variables ``0 .. num_vars - 1``.

    ``levels[k]`` is the BDD level of variable ``k`` (increasing; by default
    ``k``); other levels (a compiler's auxiliary variables) must not occur
    in the roots.  A decision node on ``x`` becomes ``(¬x ∧ low) ∨ (x ∧
    high)``: deterministic (the sides disagree on ``x``) and decomposable
    (``x`` is above both children).  Smoothness needs every variable an edge
    skips conjoined as ``x_k ∨ ¬x_k``; these come as shared blocks of a
    segment tree over the variables (:mod:`doorlog.kc.bdd.segments`), so a
    long skip costs O(log n) edges, not O(n).
    """
    levels = list(range(num_vars)) if levels is None else list(levels)
    variable_at = {level: k for k, level in enumerate(levels)}

    def variables_above(level: int) -> int:
        return bisect.bisect_left(levels, level)

    nnf = NNF()
    smooth = _Smoothing(nnf, num_vars)
    signed = _signed_nodes(bdd, roots.values())
    image = {bdd.false: nnf.false, bdd.true: nnf.true}
    positive = [nnf.literal(k, True) for k in range(num_vars)]
    negative = [nnf.literal(k, False) for k in range(num_vars)]
    level_of = bdd.level
    for u in sorted(signed, key=level_of, reverse=True):
        level, low, high = bdd.succ(u)
        k = variable_at.get(level)
        if k is None:
            raise InvalidArgument("A root depends on a BDD level outside the formula's variables")
        image[u] = nnf.disjoin([
            nnf.conjoin([negative[k], smooth(k + 1, variables_above(level_of(low))),
                         image[low]]),
            nnf.conjoin([positive[k], smooth(k + 1, variables_above(level_of(high))),
                         image[high]])])
    return nnf, {name: nnf.conjoin([smooth(0, variables_above(level_of(u))), image[u]])
                 if u != bdd.false else nnf.false for name, u in roots.items()}


def _signed_nodes(bdd: BDD, roots: Iterable[int]) -> set[int]:
    """Every non-terminal signed node reachable from ``roots``."""
    seen: set[int] = set()
    stack = [u for u in roots if u > bdd.true]
    while stack:
        u = stack.pop()
        if u not in seen:
            seen.add(u)
            stack.extend(v for v in (bdd.low(u), bdd.high(u)) if v > bdd.true)
    return seen


class _Smoothing:
    """``AND(x_k ∨ ¬x_k for k in a..b-1)`` built from shared segment-tree blocks."""

    def __init__(self, nnf: NNF, num_vars: int):
        self.nnf = nnf
        self.size = tree_size(num_vars)
        self.num_vars = num_vars
        self._blocks: dict[int, int] = {}
        self._ranges: dict[tuple[int, int], int] = {}

    def __call__(self, a: int, b: int) -> int:
        b = min(b, self.num_vars)
        if b - a <= 0:
            return self.nnf.true
        node = self._ranges.get((a, b))
        if node is None:
            node = self._ranges[(a, b)] = self.nnf.conjoin(
                [self._block(i) for i in tiling(a, b, self.size)])
        return node

    def _block(self, index: int) -> int:
        node = self._blocks.get(index)
        if node is None:
            if index >= self.size:
                k = index - self.size
                node = self.nnf.disjoin([self.nnf.literal(k, True), self.nnf.literal(k, False)])
            else:
                node = self.nnf.conjoin([self._block(2 * index), self._block(2 * index + 1)])
            self._blocks[index] = node
        return node
