"""Compile a (possibly cyclic) formula into BDDs, one unit of atoms at a time.

Atom definitions are compiled bottom-up, one unit (:mod:`.units`: a strongly
connected set of atoms, possibly grown) at a time in dependency order.  An
acyclic atom is the disjunction of its bodies' conjunctions.  A cyclic unit
gets one BDD variable per atom, its definitions become equations over them,
and :mod:`.fixpoint` solves them for their least solution by elimination,
computing final functions only for the atoms used outside the unit.  Every
intermediate is an exact least solution of a subsystem, so no iteration of
the consequence operator (TP-compilation, whose iterates are bounded-depth
approximations much bigger than the answers) and no cycle breaking
(ProbLog's exponential step on grids) is needed.
"""

from __future__ import annotations

from doorlog.errors import InvalidArgument
from doorlog.kc import analysis
from doorlog.kc.analysis import is_cyclic, wrapped_node
from doorlog.kc.bdd import BDD
from doorlog.kc.bdd import NodeLimitExceeded as BDDNodeLimitExceeded
from doorlog.kc.bdd_compiler.fixpoint import least_solution
from doorlog.kc.bdd_compiler.to_nnf import bdd_to_nnf
from doorlog.kc.bdd_compiler.units import compilation_units
from doorlog.kc.circuit import Circuit, CircuitSize, NodeLimitExceeded, Weights
from doorlog.kc.formula import Body, Formula
from doorlog.kc.nnf import NNF, unknown_root


class BDDCircuit(Circuit):
    """One shared BDD manager; a BDD per root conjoined with the constraints."""

    order_sensitive = True

    def __init__(self, formula: Formula, node_limit: int | None = None):
        super().__init__(formula, node_limit)
        self.bdd = BDD(node_limit=node_limit)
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
                self._atom_level[atom] = self.bdd.add_var(f"atom{atom}")

        for var, label in enumerate(formula.labels):
            add_atom_variables(var)
            self._level_of.append(self.bdd.add_var(str(label)))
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

    def size(self) -> CircuitSize:
        nodes = self.bdd.node_count(list(self.nodes.values()))
        return CircuitSize(nodes, 2 * nodes)

    def to_dot(self) -> str:
        return self.bdd.to_dot(self.nodes, [self.bdd.var_name(level)
                                            for level in range(self.bdd.num_vars)])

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


