"""The E-step's arithmetic over one group's rows: plain Python for small jobs, numpy for big.

:class:`~doorlog.lfi.groups.ExampleGroup` decides what to weigh and what to
count (its :class:`Layout`) and turns the results into expected counts; a
*pass* does the per-row arithmetic: weighs every distinct example (row)
under the current probabilities, runs the circuit's upward and downward
passes, and sums the rows' contributions to each counted variable,

    hits = sum_r m_r P(x | e_r)                       (no body), or
    hits = sum_r m_r max(0, P(x | e_r) - p (1 - P(B | e_r))),
    support = sum_r m_r (1 or P(B | e_r)),

``m_r`` the row's multiplicity, or 0 where the row's own ground program
lacks the choice (see :meth:`~doorlog.lfi.groups.ExampleGroup._relevance`).

Two passes compute exactly this: :class:`PlainPass` here, row by row over a
:class:`~doorlog.kc.plain.PlainCircuit`, and
:class:`~doorlog.lfi.array_pass.ArrayPass`, all rows at once over a
:class:`~doorlog.kc.flat.FlatCircuit`.  Decision: a job of at most
``PLAIN_CELLS`` cells (rows x the circuit's edges, :meth:`Circuit.size
<doorlog.kc.circuit.Circuit.size>`: a BDD's, whose NNF has 1-2.5 times
as many) takes the plain pass; numpy's fixed cost per call (and ~0.2 s to
import it) outweighs its speed below that size, and a small ``doorlog lfi``
then never imports numpy.  Both do the same arithmetic in the same order
where it matters, so their learnt weights agree to rounding (tests force
each).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from doorlog.kc.plain import PlainCircuit

PLAIN_CELLS = 2000
"""Largest rows x circuit edges evaluated by the plain pass (by default): where the
two passes took about as long per E-step (see benchmarks/README.md)."""

BACKENDS = ("auto", "plain", "numpy")
"""How a learner evaluates its E-step: by size, always plain, always numpy."""

Mask = Sequence[bool]
"""Per row: whether it is meant (impossible rows, rows to keep)."""


@dataclass(frozen=True)
class Layout:
    """What each formula variable is, for weighing rows and reading counts off them."""

    variables: int
    columns: int
    """The observed atoms: a row has one code per atom (1 true, 0 false, -1 not observed)."""
    indicators: tuple[tuple[int, int], ...]
    """(variable, column) of each observed atom's indicator: weighted (1, 0) where the
    row observes it true, (0, 1) false, (1, 1) not observed.  Other indicators
    (a body's) are always (1, 1)."""
    choices: tuple[tuple[int, bool], ...]
    """(variable, in a group) of each choice: weighted (1 - p, p), or (1, p) for a
    head of an annotated disjunction (its group's constraint excludes the rest)."""
    counted: tuple[tuple[int, int | None], ...]
    """(variable, its body's indicator variable or None) of each counted choice."""


@dataclass
class Expected:
    """A pass's sums: the log-likelihood and, per counted choice, its hits and support."""

    log_likelihood: float
    hits: list[float]
    support: list[float]


def log(x: float) -> float:
    """ln x, ``-inf`` for 0."""
    return math.log(x) if x > 0.0 else -math.inf


class PlainPass:
    """The rows of a small group, evaluated one by one without numpy."""

    def __init__(self, circuit: PlainCircuit, root: str, layout: Layout,
                 rows: Sequence[Sequence[int]], multiplicity: Sequence[float],
                 counted: Sequence[Sequence[bool]] | None):
        self.circuit, self.root, self.layout = circuit, root, layout
        self.rows, self.multiplicity, self.counted = rows, multiplicity, counted

    def expected(self, p: Sequence[float]) -> Expected | Mask:
        """The sums under probabilities ``p`` (per variable), or the mask of the rows
        they make impossible."""
        log_z, marginals = self.circuit.log_marginals(*self._log_weights(self.rows, p),
                                                      self.circuit.roots[self.root])
        if -math.inf in log_z:
            return [z == -math.inf for z in log_z]
        weights = self.multiplicity
        hits, support = [], []
        for k, (var, body) in enumerate(self.layout.counted):
            if self.counted is not None:
                weights = [m if c[k] else 0.0
                           for m, c in zip(self.multiplicity, self.counted, strict=True)]
            if body is None:
                hits.append(sum(m * row[var] for m, row in zip(weights, marginals, strict=True)))
                support.append(sum(weights))
            else:
                q = p[var]
                hits.append(sum(m * max(0.0, row[var] - q * (1.0 - row[body]))
                                for m, row in zip(weights, marginals, strict=True)))
                support.append(sum(m * row[body]
                                   for m, row in zip(weights, marginals, strict=True)))
        log_likelihood = sum(m * z for m, z in zip(self.multiplicity, log_z, strict=True))
        return Expected(log_likelihood, hits, support)

    def log_counts(self, rows: Sequence[Sequence[int]], p: Sequence[float]) -> list[float]:
        """ln P(row) for other rows over the same atoms (``-inf`` if impossible)."""
        return self.circuit.log_wmc(*self._log_weights(rows, p), self.circuit.roots[self.root])

    def without(self, keep: Mask) -> PlainPass:
        """The pass over the rows ``keep`` marks."""
        def kept(values):
            return [v for v, k in zip(values, keep, strict=True) if k]
        return PlainPass(self.circuit, self.root, self.layout, kept(self.rows),
                         kept(self.multiplicity),
                         None if self.counted is None else kept(self.counted))

    def _log_weights(self, rows: Sequence[Sequence[int]], p: Sequence[float]
                     ) -> tuple[list[list[float]], list[list[float]]]:
        """Log weights (rows x variables): the choices' from ``p``, the indicators' from
        the rows, every other variable (1, 1)."""
        base1, base0 = [0.0] * self.layout.variables, [0.0] * self.layout.variables
        for var, in_group in self.layout.choices:
            base1[var] = log(p[var])
            base0[var] = 0.0 if in_group else log(1.0 - p[var])
        all1, all0 = [], []
        for row in rows:
            w1, w0 = base1.copy(), base0.copy()
            for var, column in self.layout.indicators:
                value = row[column]
                if value == 0:
                    w1[var] = -math.inf
                elif value == 1:
                    w0[var] = -math.inf
            all1.append(w1)
            all0.append(w0)
        return all1, all0
