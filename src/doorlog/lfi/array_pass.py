"""The E-step's arithmetic over all rows of a group at once, with numpy.

The same sums as :class:`~doorlog.lfi.passes.PlainPass` (see
:mod:`doorlog.lfi.passes`), each a few array operations over all rows:
one batched pass of the circuit's :class:`~doorlog.kc.flat.FlatCircuit`,
then one dot product per counted choice.  For groups too big for the
plain pass (many distinct examples, large circuits).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from doorlog.kc.flat import FlatCircuit
from doorlog.lfi.passes import Expected, Layout, Mask


class ArrayPass:
    """The rows of a group as arrays, evaluated in one batch."""

    def __init__(self, flat: FlatCircuit, root: str, layout: Layout,
                 rows: Sequence[Sequence[int]], multiplicity: Sequence[float],
                 counted: Sequence[Sequence[bool]] | None):
        self.flat, self.root, self.layout = flat, root, layout
        self.rows = _int8_rows(rows, layout.columns)
        self.multiplicity = np.asarray(multiplicity, dtype=float)
        self.counted = None if counted is None else np.asarray(counted, dtype=bool).reshape(
            len(self.rows), len(layout.counted))

    def expected(self, p: Sequence[float]) -> Expected | Mask:
        """The sums under probabilities ``p`` (per variable), or the mask of the rows
        they make impossible."""
        log_z, marginals = self.flat.log_marginals(*self._log_weights(self.rows, p),
                                                   self.flat.roots[self.root])
        impossible = ~np.isfinite(log_z)
        if impossible.any():
            return impossible
        hits, support = [], []
        weight = self.multiplicity
        for k, (var, body) in enumerate(self.layout.counted):
            if self.counted is not None:
                weight = self.multiplicity * self.counted[:, k]
            p_true = marginals[:, var]
            if body is None:
                hits.append(float(weight @ p_true))
                support.append(float(weight.sum()))
            else:
                p_body = marginals[:, body]
                hits.append(float(weight @ np.maximum(0.0, p_true - p[var] * (1.0 - p_body))))
                support.append(float(weight @ p_body))
        return Expected(float(self.multiplicity @ log_z), hits, support)

    def log_counts(self, rows: Sequence[Sequence[int]], p: Sequence[float]) -> list[float]:
        """ln P(row) for other rows over the same atoms (``-inf`` if impossible)."""
        logs = self._log_weights(_int8_rows(rows, self.layout.columns), p)
        return [float(z) for z in self.flat.log_wmc(*logs, [self.root])[:, 0]]

    def without(self, keep: Mask) -> ArrayPass:
        """The pass over the rows ``keep`` marks."""
        mask = np.asarray(keep, dtype=bool)
        other = ArrayPass.__new__(ArrayPass)
        other.flat, other.root, other.layout = self.flat, self.root, self.layout
        other.rows, other.multiplicity = self.rows[mask], self.multiplicity[mask]
        other.counted = None if self.counted is None else self.counted[mask]
        return other

    def _log_weights(self, rows: np.ndarray, p: Sequence[float]
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Log weights (rows x variables): the choices' from ``p``, the indicators' from
        the rows, every other variable (1, 1)."""
        shape = (len(rows), self.layout.variables)
        w1, w0 = np.ones(shape), np.ones(shape)
        for var, column in self.layout.indicators:
            observed = rows[:, column]
            w1[:, var], w0[:, var] = observed != 0, observed != 1
        for var, in_group in self.layout.choices:
            w1[:, var], w0[:, var] = p[var], (1.0 if in_group else 1.0 - p[var])
        with np.errstate(divide="ignore"):
            return np.log(w1), np.log(w0)


def _int8_rows(rows: Sequence[Sequence[int]], columns: int) -> np.ndarray:
    """Rows of codes (1 true, 0 false, -1 not observed) as a (rows, columns) array."""
    return np.asarray(rows, dtype=np.int8).reshape(len(rows), columns)
