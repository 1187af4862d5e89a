"""Log-space counts and marginals of a small NNF circuit, one row at a time, without numpy.

:class:`~doorlog.kc.flat.FlatCircuit` evaluates a batch of weight rows with
a few numpy calls per level of the circuit; on a circuit of a few dozen
nodes and a handful of rows those calls cost more than the arithmetic, and
importing numpy (~0.2 s) more than a whole small learning run.
:class:`PlainCircuit` runs the same two passes in plain Python, node by
node, so a small job never imports numpy.

Decision: the arithmetic is FlatCircuit's, step for step, so that the two
agree to rounding (~1e-15) and a learner may use either: upward in log
space with a zero weight as the finite ``LOG_ZERO`` (an AND adds its
children's logs left to right, an OR is their ``logaddexp`` left to right),
downward in linear space (an OR passes each child ``exp(child - parent)``
of its flow, an AND passes its flow unchanged), a row whose count is below
``LOG_ZERO / 2`` reported as ``-inf`` with marginals ``nan``.  The circuit
must be smooth, as for FlatCircuit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from doorlog.kc.nnf import AND, LIT_FALSE, LIT_TRUE, NNF, OR
from doorlog.kc.semiring import LOG_ZERO


class PlainCircuit:
    """The nodes below some named roots of an NNF, renumbered 0.. in topological order."""

    def __init__(self, nnf: NNF, roots: Mapping[str, int], num_vars: int):
        nodes = nnf.below(roots.values())
        new = {node: i for i, node in enumerate(nodes)}
        self.roots = {name: new[node] for name, node in roots.items()}
        self.num_vars = num_vars
        self.node_count = len(nodes)
        self._positive: list[tuple[int, int]] = []
        """(node, variable) of each positive literal."""
        self._negative: list[tuple[int, int]] = []
        self._constants: list[tuple[int, float]] = []
        """Empty gates: true (log 1) and false (``LOG_ZERO``)."""
        self._gates: list[tuple[int, bool, tuple[int, ...]]] = []
        """(node, is an AND, children), children first."""
        for node in nodes:
            kind, children = nnf.kinds[node], nnf.children[node]
            if kind == LIT_TRUE:
                self._positive.append((new[node], nnf.vars[node]))
            elif kind == LIT_FALSE:
                self._negative.append((new[node], nnf.vars[node]))
            elif not children:
                self._constants.append((new[node], 0.0 if kind == AND else LOG_ZERO))
            else:
                assert kind in (AND, OR)
                self._gates.append((new[node], kind == AND, tuple(new[c] for c in children)))

    def log_marginals(self, log_w1: Sequence[Sequence[float]], log_w0: Sequence[Sequence[float]],
                      root: int) -> tuple[list[float], list[list[float]]]:
        """ln WMC of ``root`` and the posterior marginal of every variable, per row of
        log weights (rows x variables); rows whose count is 0 get ``-inf`` and ``nan``."""
        log_z, marginals = [], []
        for w1, w0 in zip(log_w1, log_w0, strict=True):
            values = self._upward(w1, w0)
            if values[root] < LOG_ZERO / 2:
                log_z.append(-math.inf)
                marginals.append([math.nan] * self.num_vars)
                continue
            log_z.append(values[root])
            flow = self._downward(values, root)
            row = [0.0] * self.num_vars
            for node, var in self._positive:
                row[var] = min(flow[node], 1.0)
            marginals.append(row)
        return log_z, marginals

    def log_wmc(self, log_w1: Sequence[Sequence[float]], log_w0: Sequence[Sequence[float]],
                root: int) -> list[float]:
        """ln WMC of ``root`` per row of log weights (``-inf`` for a count of 0)."""
        counts = (self._upward(w1, w0)[root] for w1, w0 in zip(log_w1, log_w0, strict=True))
        return [-math.inf if v < LOG_ZERO / 2 else v for v in counts]

    def _upward(self, w1: Sequence[float], w0: Sequence[float]) -> list[float]:
        values = [0.0] * self.node_count
        for node, var in self._positive:
            values[node] = max(w1[var], LOG_ZERO)
        for node, var in self._negative:
            values[node] = max(w0[var], LOG_ZERO)
        for node, value in self._constants:
            values[node] = value
        log1p, exp = math.log1p, math.exp
        for node, is_and, children in self._gates:
            first, *rest = children
            total = values[first]
            if is_and:
                for child in rest:
                    total += values[child]
            else:
                for child in rest:
                    other = values[child]
                    # numpy's logaddexp: the larger plus log1p(exp(-difference))
                    if total == other:
                        total += _LN2
                    elif total > other:
                        total += log1p(exp(other - total))
                    else:
                        total = other + log1p(exp(total - other))
            values[node] = total
        return values

    def _downward(self, values: list[float], root: int) -> list[float]:
        flow = [0.0] * self.node_count
        flow[root] = 1.0
        exp = math.exp
        for node, is_and, children in reversed(self._gates):
            share = flow[node]
            if not share:
                continue
            if is_and:
                for child in children:
                    flow[child] += share
            else:
                value = values[node]
                for child in children:
                    flow[child] += share * exp(values[child] - value)
        return flow


_LN2 = math.log(2.0)
