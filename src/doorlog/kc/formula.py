"""The propositional input of every knowledge compiler.

A ``Formula`` is plain data: numbered Boolean variables with weights, atom
definitions over them (possibly cyclic, positively only), exactly-one
constraints, indicator equivalences and named roots.  Compilers know nothing
of where it comes from; :mod:`doorlog.compilation.translate` builds one from
(an independent part of) a ground program, and tests write them by hand.

Literals are node ids, negative for negation.  A node is a variable (it is
in ``variable_of``), an atom (it is in ``definitions``), or false.  The
variable numbering is the variable order the compilers follow.

>>> f = Formula()
>>> x = f.add_variable((0.7, 0.3), "rain")
>>> f.variable_of[1] = x
>>> f.definitions[2] = [(1,)]          # atom 2 :- node 1
>>> f.roots["wet"] = (2,)
>>> f.variable_count, f.labels
(1, ['rain'])
"""

from __future__ import annotations

from dataclasses import dataclass, field

Body = tuple[int, ...]


@dataclass
class Formula:
    """Weighted Boolean variables, atom definitions over them, and named roots.

    Invariant: ``weights`` and ``labels`` have one entry per variable, and
    every variable in ``variable_of``, ``groups`` and ``indicators`` is below
    ``variable_count``.
    """

    weights: list[tuple[float, float]] = field(default_factory=list)
    """Per variable: (weight when false, weight when true)."""
    labels: list[object] = field(default_factory=list)
    """Per variable, what it stands for; compilers only print it (``str``)."""
    variable_of: dict[int, int] = field(default_factory=dict)
    definitions: dict[int, list[Body]] = field(default_factory=dict)
    """Per atom node: its bodies (a disjunction of conjunctions of literals)."""
    groups: list[list[int]] = field(default_factory=list)
    """Exactly-one constraints, as lists of variables."""
    roots: dict[str, Body] = field(default_factory=dict)
    """Named conjunctions of literals to compile (always under the constraints)."""
    indicators: list[tuple[int, int]] = field(default_factory=list)
    """Constraints ``variable <=> literal``: an observed atom's indicator variable.

    Weighting an indicator (0, 1), (1, 0) or (1, 1) conditions on the atom
    being true, false or unobserved, so one circuit serves every example that
    observes the same atoms (see :mod:`doorlog.lfi.groups`)."""
    order: str | None = None
    """The name of the variable order the numbering follows, if its builder gave one."""

    @property
    def variable_count(self) -> int:
        return len(self.weights)

    def add_variable(self, weight: tuple[float, float], label: object) -> int:
        """Append a variable (the next in the order) and return its number."""
        self.weights.append(weight)
        self.labels.append(label)
        return len(self.weights) - 1
