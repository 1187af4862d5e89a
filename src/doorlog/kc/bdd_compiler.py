"""Compile a (possibly cyclic) formula into BDDs by TP-compilation.

Atom definitions are compiled bottom-up, one strongly connected set of atoms
at a time in dependency order.  An acyclic atom is the disjunction of its
bodies' conjunctions.  A cyclic set is solved as the least fixpoint of the
immediate-consequence operator over BDDs (Vlasselaer et al., "Tp-Compilation
for Inference in Probabilistic Logic Programs", IJCAI 2015): every atom starts
false and is recomputed from the current BDDs of its bodies until no BDD
changes.  Canonical BDDs make "no change" a comparison of node ids, and no
cycle breaking (ProbLog's exponential step on grids) is needed.
"""

from __future__ import annotations

from collections import deque

from doorlog.errors import NegativeCycle
from doorlog.kc.bdd import BDD
from doorlog.kc.circuit import Circuit, CircuitSize, Weights, register
from doorlog.kc.formula import Body, Formula


@register("bdd")
class BDDCircuit(Circuit):
    """One shared BDD manager; a BDD per root conjoined with the constraints."""

    def __init__(self, formula: Formula):
        super().__init__(formula)
        self.bdd = BDD()
        for label in formula.labels:
            self.bdd.add_var(str(label))
        self._atoms: dict[int, int] = {}
        for scc in strongly_connected_atoms(formula.definitions):
            self._compile_scc(scc)
        constraints = self.bdd.conjoin([self._exactly_one(g) for g in formula.groups])
        self.nodes = {name: self.bdd.apply_and(self._conjunction(lits), constraints)
                      for name, lits in formula.roots.items()}

    def wmc(self, root: str, weights: Weights | None = None) -> float:
        return self.bdd.wmc(self.nodes[root], weights or self.formula.weights)

    def size(self) -> CircuitSize:
        nodes = self.bdd.node_count(list(self.nodes.values()))
        return CircuitSize(nodes, 2 * nodes)

    def to_dot(self) -> str:
        return self.bdd.to_dot(self.nodes, [str(label) for label in self.formula.labels])

    # --- compilation -----------------------------------------------------------------

    def _literal(self, lit: int) -> int:
        node = abs(lit)
        var = self.formula.variable_of.get(node)
        value = self.bdd.var(var) if var is not None else self._atoms.get(node, self.bdd.false)
        return self.bdd.negate(value) if lit < 0 else value

    def _conjunction(self, body: Body) -> int:
        return self.bdd.conjoin([self._literal(lit) for lit in body])

    def _definition(self, atom: int) -> int:
        return self.bdd.disjoin([self._conjunction(b) for b in self.formula.definitions[atom]])

    def _compile_scc(self, scc: list[int]) -> None:
        members = set(scc)
        cyclic = len(scc) > 1 or any(
            abs(lit) == scc[0] for body in self.formula.definitions[scc[0]] for lit in body)
        if not cyclic:
            self._atoms[scc[0]] = self._definition(scc[0])
            return
        for atom in scc:
            for body in self.formula.definitions[atom]:
                if any(lit < 0 and -lit in members for lit in body):
                    raise NegativeCycle(
                        f"Negative cycle detected among {len(scc)} ground atoms")
            self._atoms[atom] = self.bdd.false
        self._fixpoint(scc, members)

    def _fixpoint(self, scc: list[int], members: set[int]) -> None:
        """Chaotic iteration: recompute an atom only when an atom it uses changed."""
        users: dict[int, list[int]] = {atom: [] for atom in scc}
        for atom in scc:
            for child in {abs(lit) for body in self.formula.definitions[atom] for lit in body}:
                if child in members:
                    users[child].append(atom)
        pending = deque(scc)
        queued = set(scc)
        while pending:
            atom = pending.popleft()
            queued.discard(atom)
            new = self._definition(atom)
            if new != self._atoms[atom]:
                self._atoms[atom] = new
                for user in users[atom]:
                    if user not in queued:
                        queued.add(user)
                        pending.append(user)

    def _exactly_one(self, group: list[int]) -> int:
        bdd = self.bdd
        exactly, none_yet = bdd.false, bdd.true
        for var in reversed(group):
            x = bdd.var(var)
            exactly = bdd.ite(x, none_yet, exactly)
            none_yet = bdd.apply_and(bdd.negate(x), none_yet)
        return exactly


def strongly_connected_atoms(definitions: dict[int, list[Body]]) -> list[list[int]]:
    """Tarjan's SCCs of the atom dependency graph, dependencies first (iterative)."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    result: list[list[int]] = []

    def successors(atom: int) -> list[int]:
        return list(dict.fromkeys(
            abs(lit) for body in definitions[atom] for lit in body if abs(lit) in definitions))

    for start in definitions:
        if start in index:
            continue
        work = [(start, iter(successors(start)))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            atom, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(successors(child))))
                    break
                if child in on_stack:
                    low[atom] = min(low[atom], index[child])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[atom])
                if low[atom] == index[atom]:
                    scc = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        scc.append(member)
                        if member == atom:
                            break
                    result.append(scc)
    return result
