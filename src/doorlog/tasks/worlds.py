"""What the tasks share: a part's worlds, with or without its circuit.

A *world* of a part is a value for every variable of its formula (every
probabilistic choice it depends on).  The queries' values in a world are
read off the least model of the ground program (:class:`Worlds`), so a
circuit is compiled for the evidence alone, never for the queries: a
query's circuit can cost far more than the evidence's (a cyclic program's
query atoms need final functions the evidence does not).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from random import Random

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.compilation.translate import ChoiceVariable, NoneVariable, formula_for
from doorlog.grounding.ground_program import GroundProgram
from doorlog.inference import Part
from doorlog.kc.analysis import strongly_connected_atoms
from doorlog.kc.circuit import Circuit
from doorlog.kc.formula import Formula


class Worlds:
    """A part's formula, and what a world of it says.

    The queries come from the least model of the world: the atoms'
    strongly connected sets in dependency order, each iterated to its
    fixpoint (cycles are positive; a negation refers to a set already
    done), linear in the program per world.
    """

    def __init__(self, part: Part, formula: Formula) -> None:
        self.part = part
        self.formula = formula
        self.units = strongly_connected_atoms(formula.definitions)

    def queries(self, world: Sequence[bool]) -> dict[str, bool]:
        """The value of each of the part's queries in ``world``."""
        formula, true = self.formula, set()

        def holds(lit: int) -> bool:
            node = abs(lit)
            var = formula.variable_of.get(node)
            value = world[var] if var is not None else node in true
            return value if lit > 0 else not value

        for unit in self.units:
            changed = True
            while changed:
                changed = False
                for atom in unit:
                    if atom not in true and any(all(map(holds, body))
                                                for body in formula.definitions[atom]):
                        true.add(atom)
                        changed = True
        return {name: holds(lit) for name, lit in self.part.queries.items()}

    def choices(self, world: Sequence[bool], skip: Collection[int] = ()
                ) -> list[tuple[str, bool]]:
        """(label, value) of each probabilistic fact and AD head of ``world`` but the
        variables ``skip``, in variable order (an AD's implicit "none" is left out)."""
        return [(str(label), value) for var, (label, value) in enumerate(zip(
            self.formula.labels, world, strict=True))
                if type(label) is ChoiceVariable and var not in skip]

    def log_weight(self, world: Sequence[bool],
                   weights: Sequence[tuple[float, float]] | None = None) -> float:
        """ln of the product of the world's literal weights (the formula's, or these)."""
        return sum(math.log(w[value]) if w[value] > 0 else -math.inf
                   for w, value in zip(weights or self.formula.weights, world, strict=True))

    def lumped_weights(self) -> tuple[list[tuple[float, float]], set[int]]:
        """The weights with each unused AD head's probability moved to its group's
        "none", and those heads' variables.

        Grounding reaches heads that no body, query or evidence uses (``c :- a,
        fail.`` reaches ``a``); for the most probable world, such a head is
        not a value apart from "none" (no atom tells them apart), or the answer
        would depend on what grounding happened to reach.  A group whose
        heads add up to 1 has no "none" and keeps its weights.
        """
        formula = self.formula
        used = {abs(lit) for bodies in formula.definitions.values() for body in bodies
                for lit in body}
        used |= {abs(lit) for lit in (*self.part.queries.values(), *self.part.evidence)
                 if lit is not None}
        weights, lumped = list(formula.weights), set()
        for group in formula.groups:
            none = group[-1] if type(formula.labels[group[-1]]) is NoneVariable else None
            if none is None:
                continue
            for var in group[:-1]:
                label = formula.labels[var]
                if type(label) is ChoiceVariable and label.node not in used:
                    weights[none] = (1.0, weights[none][1] + weights[var][1])
                    weights[var] = (1.0, 0.0)
                    lumped.add(var)
        return weights, lumped


class PartCircuit(Worlds):
    """A part compiled with an ``evidence`` root, and with ``q:NAME`` roots (each
    query conjoined with the evidence) when its proofs are wanted."""

    def __init__(self, part: Part, circuit: Circuit) -> None:
        super().__init__(part, circuit.formula)
        self.circuit = circuit

    @classmethod
    def compile(cls, program: GroundProgram, part: Part, knowledge: str,
                portfolio: Portfolio = DEFAULT_PORTFOLIO,
                query_roots: bool = False) -> PartCircuit:
        roots = {"evidence": part.evidence}
        if query_roots:
            roots |= {f"q:{name}": (lit, *part.evidence) for name, lit in part.queries.items()}
        return cls(part, portfolio.compile(program, part.nodes, roots, knowledge,
                                           kept=_query_atoms(part)))


class Forward(Worlds):
    """A part without evidence, answered without a circuit.

    Without evidence the choices are independent (an annotated disjunction
    is one choice among its heads and "none"), so a world is drawn, or
    maximised, choice by choice: :meth:`world` draws each fact by its
    probability and each AD's head by theirs; :meth:`most_probable` takes
    each choice's likelier value (ties to true, to the first head).
    """

    def __init__(self, program: GroundProgram, part: Part) -> None:
        super().__init__(part, formula_for(program, part.nodes, {}, kept=_query_atoms(part)))
        grouped = {v for group in self.formula.groups for v in group}
        self.free = [v for v in range(self.formula.variable_count) if v not in grouped]

    def world(self, rng: Random) -> list[bool]:
        weights = self.formula.weights
        world = [False] * self.formula.variable_count
        for v in self.free:
            w0, w1 = weights[v]
            world[v] = rng.random() * (w0 + w1) < w1
        for group in self.formula.groups:
            (chosen,) = rng.choices(group, [weights[v][1] for v in group])
            world[chosen] = True
        return world

    def most_probable(self, weights: Sequence[tuple[float, float]] | None = None
                      ) -> list[bool]:
        weights = weights or self.formula.weights
        world = [weights[v][1] >= weights[v][0] for v in range(self.formula.variable_count)]
        for group in self.formula.groups:
            best = max(group, key=lambda v: weights[v][1])  # the first of equal heads
            for v in group:
                world[v] = v == best
        return world


def _query_atoms(part: Part) -> list[int]:
    """The atoms of the part's queries: :meth:`Worlds.queries` reads their definitions."""
    return [abs(lit) for lit in part.queries.values() if lit is not None]


def format_log_probability(log_p: float) -> str:
    """A probability given by its natural log, as ``%.10g``, even below the smallest float.

    >>> format_log_probability(math.log(0.144)), format_log_probability(400 * math.log(0.1))
    ('0.144', '1e-400')
    """
    if log_p == -math.inf:
        return "0"
    if log_p > -700.0:
        return f"{math.exp(log_p):.10g}"
    log10 = log_p / math.log(10)
    exponent = math.floor(log10)
    mantissa = float(f"{10 ** (log10 - exponent):.10g}")
    if mantissa >= 10.0:
        mantissa, exponent = mantissa / 10, exponent + 1
    return f"{mantissa:.10g}e{exponent:+d}"
