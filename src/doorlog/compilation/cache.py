"""Compiled circuits kept for reuse by programs of the same structure.

A circuit answers counts for any weights, so programs that differ only in
their probabilities (a theory at other parameter values: each split of an
experiment, the learnt and the smoothed model) need one compilation.  A
:class:`CircuitCache` is an object, owned by whoever reuses circuits: each
:class:`~doorlog.program.Program` has one (its batches and learning runs
share it), and a caller can pass one cache to several programs.  Nothing is
kept between owners, and dropping the owner frees the circuits.
"""

from __future__ import annotations

import copy
from collections import OrderedDict
from collections.abc import Iterable, Sequence

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.compilation.translate import ChoiceVariable, formula_for
from doorlog.grounding.ground_program import GroundProgram
from doorlog.kc.circuit import Circuit
from doorlog.kc.formula import Body, Formula

REUSED_CIRCUITS = 16
"""A cache's default capacity: compiled circuits kept (the least recently used
is dropped first).  A learning run needs one per group of examples, a door
model four."""

Structure = tuple[object, ...]


class CircuitCache:
    """Circuits by (compiler, structure of the formula), least recently used dropped first.

    ``compilations`` counts the circuits it had to compile (the misses).
    """

    def __init__(self, capacity: int = REUSED_CIRCUITS,
                 portfolio: Portfolio = DEFAULT_PORTFOLIO) -> None:
        self.capacity = capacity
        self.portfolio = portfolio
        self.compilations = 0
        self._circuits: OrderedDict[tuple[str, Structure], tuple[Circuit, Structure]] = \
            OrderedDict()
        """(compiler, structure in discovery order) -> the circuit, and the structure
        of the formula it was compiled from (in its own order)."""

    def __len__(self) -> int:
        return len(self._circuits)

    def clear(self) -> None:
        """Drop every circuit, and the memory their BDDs hold."""
        self._circuits.clear()

    def compile(self, program: GroundProgram, nodes: list[int], roots: dict[str, Body],
                knowledge: str, observed: Sequence[int] = (),
                prefer: str | None = None) -> Circuit:
        """The portfolio's circuit for ``nodes``, reusing one of the same structure.

        A reused circuit is a copy with this program's formula, built in the
        order the circuit was compiled in and checked to have the circuit's
        structure in that order too, so its weights are this program's.
        ``prefer`` (an order to try first) only matters for a first compilation.
        """
        key = (knowledge, structure(formula_for(program, nodes, roots, "discovery", observed),
                                    nodes))
        if key in self._circuits:
            self._circuits.move_to_end(key)
            cached, compiled = self._circuits[key]
            formula = formula_for(program, nodes, roots, cached.order or "deepest", observed)
            if structure(formula, nodes) == compiled:
                circuit = copy.copy(cached)
                circuit.flat = cached.flat  # the evaluation arrays, built once for every copy
                circuit.formula = formula
                return circuit
        circuit = self.portfolio.compile(program, nodes, roots, knowledge, observed, prefer)
        self.compilations += 1
        self._circuits[key] = circuit, structure(circuit.formula, nodes)
        if len(self._circuits) > self.capacity:
            self._circuits.popitem(last=False)
        return circuit


def structure(formula: Formula, nodes: list[int]) -> Structure:
    """Everything of a formula a circuit depends on (not its weights), with each
    node numbered by its place in ``nodes``, and each atom the translation added
    (:func:`~doorlog.compilation.translate.factor_common_literals`) after them,
    in its definitions' order: programs ground in another order (examples met
    in another order) have the same structure."""
    place = {node: i + 1 for i, node in enumerate(nodes)}
    for atom in formula.definitions:
        place.setdefault(atom, len(place) + 1)

    def renumbered(lits: Iterable[int]) -> tuple[int, ...]:
        return tuple(place[lit] if lit > 0 else -place[-lit] for lit in lits)

    return (tuple(label.name if isinstance(label, ChoiceVariable) else type(label).__name__
                  for label in formula.labels),
            tuple((place[node], var) for node, var in formula.variable_of.items()),
            tuple((place[atom], tuple(map(renumbered, bodies)))
                  for atom, bodies in formula.definitions.items()),
            tuple(map(tuple, formula.groups)),
            tuple((name, renumbered(lits)) for name, lits in formula.roots.items()),
            tuple((var, renumbered((lit,))) for var, lit in formula.indicators))
