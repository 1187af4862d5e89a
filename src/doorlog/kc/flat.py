"""Batched, log-space evaluation of a frozen NNF circuit with numpy.

A :class:`FlatCircuit` stores an NNF DAG as arrays: node kinds, literal
variables, and children in CSR form, with the gates grouped into *levels* by
height (a gate's level is one more than its highest child's).  Every gate of
one level is evaluated for every row of a weight batch by a handful of numpy
calls (``reduceat`` over the concatenated children), so the Python loop runs
once per level, not once per node or per example.

Evaluation is in any batched semiring (:mod:`doorlog.kc.semiring`:
probability, log-probability, max-product, gradient); counts and marginals
are in log space: an AND adds its children's logs, an OR takes their
log-sum-exp.  Weights far below the smallest float (an evidence of
probability 1e-400 is ``-921`` here) are therefore exact.  A zero weight is
the finite ``LOG_ZERO`` (-1e30) rather than ``-inf``: sums and differences of
finite numbers never make ``nan``, so the passes need no special cases, and
anything within a factor of 2 of ``LOG_ZERO`` is reported as exactly 0.

:meth:`FlatCircuit.log_marginals` adds the downward pass, in linear space
because what it carries is bounded: the *flow* of a node, the share of the
root's weighted models that pass through it, starting at 1 on the root.  An
AND passes its flow to every child; an OR splits it in proportion to its
children's values, ``exp(child - parent)``, a number in [0, 1] that no
quotient of tiny counts can spoil.  The flow of a positive literal is its
variable's posterior marginal.

Gates of one height are grouped by kind and number of children, so each
group is one gather into a (gates, children, rows) block and one reduction.

The circuit must be smooth (every OR's children mention the same variables,
and every root mentions all ``num_vars`` variables) for counts to be weighted
model counts and for the marginals of all variables to be read off the leaves.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from doorlog.errors import InvalidArgument
from doorlog.kc.nnf import AND, LIT_FALSE, LIT_TRUE, NNF, unknown_root
from doorlog.kc.semiring import LOG_ZERO, LogProbability, MaxProduct, Semiring

CHUNK_CELLS = 1 << 22
"""Rows are evaluated in chunks so that one (nodes or edges) x rows array stays this small."""


@dataclass
class _Gates:
    """Gates of one height, one kind and one number of children."""

    is_and: bool
    nodes: np.ndarray
    children: np.ndarray
    """Shape (gates, children)."""


@dataclass
class _Edges:
    """Edges parent -> child, in some order."""

    parents: np.ndarray
    children: np.ndarray

    def __len__(self) -> int:
        return len(self.children)


@dataclass
class _Incoming:
    """The edges into the nodes of one height, for the downward pass.

    Edges from ANDs pass their parent's flow on unchanged; edges from ORs
    pass the child's share of the parent's value, the only ones that need an
    ``exp``.  Edges into negative literals are left out: nothing reads their
    flow.  Children with one parent are assigned directly; the edges of
    shared children are sorted by child and summed per segment.
    """

    single_from_and: _Edges
    single_from_or: _Edges
    shared_children: np.ndarray
    """The distinct children with several parents, in the order of their segments."""
    offsets: np.ndarray
    shared_edges: int
    shared_from_and: _Edges
    shared_from_or: _Edges
    shared_and_at: np.ndarray
    """Positions of ``shared_from_and``'s edges among the shared edges (sorted by child)."""
    shared_or_at: np.ndarray


class FlatCircuit:
    """A frozen NNF circuit with named roots over ``num_vars`` variables."""

    def __init__(self, kinds: np.ndarray, vars_: np.ndarray, starts: np.ndarray,
                 children: np.ndarray, roots: Mapping[str, int], num_vars: int):
        self.kinds, self.vars, self.starts, self.child_index = kinds, vars_, starts, children
        self.roots = dict(roots)
        self.num_vars = num_vars
        self.node_count = len(kinds)
        self.edge_count = len(children)
        self._levels, heights = self._make_levels()
        self._incoming = self._make_incoming(heights)
        self._pos = np.flatnonzero(kinds == LIT_TRUE)
        self._neg = np.flatnonzero(kinds == LIT_FALSE)
        self._true = np.flatnonzero((kinds == AND) & (starts[:-1] == starts[1:]))
        self._false = np.flatnonzero((kinds > AND) & (starts[:-1] == starts[1:]))

    @classmethod
    def from_nnf(cls, nnf: NNF, roots: Mapping[str, int], num_vars: int) -> FlatCircuit:
        nodes = nnf.below(roots.values())
        new = {node: i for i, node in enumerate(nodes)}
        counts = [len(nnf.children[n]) for n in nodes]
        starts = np.zeros(len(nodes) + 1, dtype=np.int64)
        np.cumsum(counts, out=starts[1:])
        children = np.fromiter((new[c] for n in nodes for c in nnf.children[n]),
                               dtype=np.int64, count=int(starts[-1]))
        kinds = np.array([nnf.kinds[n] for n in nodes], dtype=np.int8)
        vars_ = np.array([nnf.vars[n] for n in nodes], dtype=np.int64)
        return cls(kinds, vars_, starts, children,
                   {name: new[node] for name, node in roots.items()}, num_vars)

    # --- structure ---------------------------------------------------------------------

    def _heights(self) -> np.ndarray:
        """One more than the highest child; leaves 0 (children have smaller ids)."""
        heights = [0] * self.node_count
        starts, children = self.starts.tolist(), self.child_index.tolist()
        for node in range(self.node_count):
            a, b = starts[node], starts[node + 1]
            if a < b:
                heights[node] = 1 + max(heights[c] for c in children[a:b])
        return np.array(heights, dtype=np.int64)

    def _make_levels(self) -> tuple[list[list[_Gates]], np.ndarray]:
        heights = self._heights()
        arity = np.diff(self.starts)
        is_and = self.kinds == AND
        gates = np.flatnonzero(heights > 0)
        order = np.lexsort((arity[gates], ~is_and[gates], heights[gates]))
        gates = gates[order]
        key = np.stack([heights[gates], is_and[gates], arity[gates]], axis=1)
        bounds = np.flatnonzero(np.any(key[1:] != key[:-1], axis=1)) + 1
        levels: list[list[_Gates]] = [[] for _ in range(int(heights.max(initial=0)))]
        for nodes in np.split(gates, bounds) if len(gates) else []:
            k = int(arity[nodes[0]])
            edges = self.starts[nodes][:, None] + np.arange(k)[None, :]
            levels[heights[nodes[0]] - 1].append(
                _Gates(bool(is_and[nodes[0]]), nodes, self.child_index[edges]))
        return levels, heights

    def _make_incoming(self, heights: np.ndarray) -> list[_Incoming]:
        """Per height, from the top down: the edges into its nodes, grouped by child."""
        parents = np.repeat(np.arange(self.node_count), np.diff(self.starts))
        children = self.child_index
        in_degree = np.bincount(children, minlength=self.node_count)
        live = self.kinds[children] != LIT_FALSE
        parents, children = parents[live], children[live]
        order = np.lexsort((children, -heights[children]))
        parents, children = parents[order], children[order]
        child_heights = heights[children]
        top = int(heights.max(initial=0))
        cuts = np.searchsorted(-child_heights, -np.arange(top - 1, -1, -1), side="left")
        cuts = np.append(cuts, len(children))
        groups = []
        for i in range(top):
            p, c = parents[cuts[i]:cuts[i + 1]], children[cuts[i]:cuts[i + 1]]
            single = in_degree[c] == 1
            from_and = self.kinds[p] == AND
            ps, cs, shared_and = p[~single], c[~single], from_and[~single]
            distinct, offsets = np.unique(cs, return_index=True)
            groups.append(_Incoming(
                _Edges(p[single & from_and], c[single & from_and]),
                _Edges(p[single & ~from_and], c[single & ~from_and]),
                distinct, offsets, len(cs),
                _Edges(ps[shared_and], cs[shared_and]), _Edges(ps[~shared_and], cs[~shared_and]),
                np.flatnonzero(shared_and), np.flatnonzero(~shared_and)))
        return groups

    # --- evaluation --------------------------------------------------------------------

    def _root(self, root: str | None) -> int:
        if root is None:
            if len(self.roots) != 1:
                raise InvalidArgument(f"Name a root: this circuit has {sorted(self.roots)}")
            return next(iter(self.roots.values()))
        if root not in self.roots:
            raise unknown_root(root, self.roots)
        return self.roots[root]

    def _weights(self, w_true: ArrayLike,
                 w_false: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
        w1 = np.atleast_2d(np.asarray(w_true, dtype=float))
        w0 = 1.0 - w1 if w_false is None else np.atleast_2d(np.asarray(w_false, dtype=float))
        if w1.shape != w0.shape or w1.shape[1] != self.num_vars:
            raise InvalidArgument(f"Weights must have shape (rows, {self.num_vars}); got "
                                  f"{w1.shape} and {w0.shape}")
        return w1, w0

    def _log_weights(self, w_true: ArrayLike,
                     w_false: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
        w1, w0 = self._weights(w_true, w_false)
        with np.errstate(divide="ignore"):
            return np.log(w1), np.log(w0)

    def _chunks(self, rows: int) -> Iterator[slice]:
        size = max(1, CHUNK_CELLS // max(1, self.node_count, self.edge_count))
        for start in range(0, rows, size):
            yield slice(start, min(rows, start + size))

    def log_wmc(self, log_w1: np.ndarray, log_w0: np.ndarray,
                roots: list[str] | None = None) -> np.ndarray:
        """ln WMC of each named root (columns) for each row of log weights."""
        names = list(self.roots) if roots is None else roots
        nodes = [self._root(name) for name in names]
        out = np.empty((len(log_w1), len(nodes)))
        for rows in self._chunks(len(log_w1)):
            values = self._upward(log_w1[rows], log_w0[rows])
            out[rows] = LogProbability().result(values[nodes].T)
        return out

    def wmc_batch(self, w_true: ArrayLike, w_false: ArrayLike | None = None,
                  root: str | None = None, log: bool = False) -> np.ndarray:
        """Weighted model count of one root for each row of weights.

        ``w_true`` and ``w_false`` have shape (rows, num_vars); ``w_false``
        defaults to ``1 - w_true``.  With ``log=True`` the result is ln WMC,
        which never underflows.
        """
        name = self._root_name(root)
        counts = self.log_wmc(*self._log_weights(w_true, w_false), [name])[:, 0]
        return counts if log else np.exp(counts)

    def _root_name(self, root: str | None) -> str:
        node = self._root(root)
        return root if root is not None else next(n for n, v in self.roots.items() if v == node)

    def marginals_batch(self, w_true: ArrayLike, w_false: ArrayLike | None = None,
                        root: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ln WMC per row, P(variable true | root) per row and variable)."""
        return self.log_marginals(*self._log_weights(w_true, w_false), self._root(root))

    def log_marginals(self, log_w1: np.ndarray, log_w0: np.ndarray,
                      root: int) -> tuple[np.ndarray, np.ndarray]:
        """ln WMC of ``root`` and the posterior marginal of every variable, per row.

        Rows whose count is 0 get marginals ``nan``.
        """
        rows_total = len(log_w1)
        log_z = np.empty(rows_total)
        marginals = np.empty((rows_total, self.num_vars))
        for rows in self._chunks(rows_total):
            values = self._upward(log_w1[rows], log_w0[rows])
            flow = self._downward(values, root)
            log_z[rows] = LogProbability().result(values[root])
            marginals[rows] = self._leaf_marginals(values, flow, root, log_w1[rows].shape)
        return log_z, marginals

    def _leaf_marginals(self, values: np.ndarray, flow: np.ndarray, root: int,
                        shape: tuple[int, ...]) -> np.ndarray:
        marginals = np.zeros((self.num_vars, shape[0]))
        marginals[self.vars[self._pos]] = flow[self._pos]
        marginals = marginals.T
        marginals[values[root] < LOG_ZERO / 2] = np.nan
        return np.minimum(marginals, 1.0)

    def _upward(self, log_w1: np.ndarray, log_w0: np.ndarray) -> np.ndarray:
        """Log values of every node (nodes x rows), from log weights (rows x variables)."""
        return self._evaluate(LogProbability(), np.maximum(log_w1, LOG_ZERO),
                              np.maximum(log_w0, LOG_ZERO))

    def _evaluate(self, semiring: Semiring[Any], pos: np.ndarray, neg: np.ndarray) -> np.ndarray:
        """Values of every node, (nodes, rows) + shape, from literal values (rows, variables)."""
        rows = len(pos)
        values = np.empty((self.node_count, rows, *semiring.shape))
        values[self._pos] = np.moveaxis(pos[:, self.vars[self._pos]], 1, 0)
        values[self._neg] = np.moveaxis(neg[:, self.vars[self._neg]], 1, 0)
        values[self._true] = semiring.constant(semiring.one, rows)
        values[self._false] = semiring.constant(semiring.zero, rows)
        for level in self._levels:
            for gates in level:
                block = values[gates.children]
                values[gates.nodes] = (semiring.times_all(block) if gates.is_and
                                       else semiring.plus_all(block))
        return values

    def evaluate(self, semiring: Semiring[Any], w_true: ArrayLike,
                 w_false: ArrayLike | None = None, roots: list[str] | None = None) -> np.ndarray:
        """The value of each named root (columns) in ``semiring``, for each row of weights.

        The result has shape (rows, roots) + ``semiring.shape``; ``w_false``
        defaults to ``1 - w_true``.  The semiring must be ``batched``.
        """
        if not semiring.batched:
            raise InvalidArgument(f"{type(semiring).__name__} has no batched form; "
                                  "evaluate it one row at a time with Circuit.evaluate")
        w1, w0 = self._weights(w_true, w_false)
        nodes = [self._root(name) for name in (list(self.roots) if roots is None else roots)]
        out = np.empty((len(w1), len(nodes), *semiring.shape))
        for rows in self._chunks(len(w1)):
            values = self._evaluate(semiring, semiring.literals(w1[rows], True),
                                    semiring.literals(w0[rows], False))
            out[rows] = np.moveaxis(semiring.result(values[nodes]), 0, 1)
        return out

    def mpe(self, w_true: ArrayLike, w_false: ArrayLike | None = None,
            root: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ln weight, variable values) of a root's most probable model, per row of weights.

        A max-product pass, then the argmax child of every OR on the way down
        (ties to the child of least id).  Rows without a model get ``-inf``.
        """
        semiring = MaxProduct()
        w1, w0 = self._weights(w_true, w_false)
        node = self._root(root)
        best = np.empty(len(w1))
        models = np.zeros(w1.shape, dtype=bool)
        for rows in self._chunks(len(w1)):
            values = self._evaluate(semiring, semiring.literals(w1[rows], True),
                                    semiring.literals(w0[rows], False))
            best[rows] = semiring.result(values[node])
            models[rows] = self._select(values, node, len(best[rows]), _argmax)
        return best, models

    def sample(self, count: int, rng: np.random.Generator, w_true: ArrayLike,
               w_false: ArrayLike | None = None, root: str | None = None) -> np.ndarray:
        """``count`` exact samples (count, variables) of a root's models, by their weights.

        One row of weights; a log-count pass, then at every OR a child drawn in
        proportion to its share of the OR's count.  The root must have a model.
        """
        w1, w0 = self._weights(w_true, w_false)
        if len(w1) != 1:
            raise InvalidArgument(f"Sample with one row of weights, not {len(w1)}")
        node = self._root(root)
        semiring = LogProbability()
        values = self._evaluate(semiring, semiring.literals(w1, True),
                                semiring.literals(w0, False))
        if values[node, 0] < LOG_ZERO / 2:
            raise InvalidArgument("No model to sample: the root's count is 0")
        size = max(1, CHUNK_CELLS // max(1, self.node_count))
        return np.concatenate([
            self._select(values, node, min(size, count - start),
                         lambda block, parents, rows: _draw(block, parents, rows, rng))
            for start in range(0, count, size)]) if count else np.zeros((0, self.num_vars), bool)

    def _select(self, values: np.ndarray, root: int, rows: int, choose: Choose) -> np.ndarray:
        """The (rows, variables) values of the models ``choose`` picks, from the top down.

        Every child of a reached AND is reached, and the child ``choose``
        picks of a reached OR: in a smooth, decomposable circuit the reached
        literals are a model.  ``values`` has ``rows`` rows, or one that
        every row shares.
        """
        reached = np.zeros((self.node_count, rows), dtype=bool)
        reached[root] = True
        for level in reversed(self._levels):
            for gates in level:
                parents = reached[gates.nodes]
                if not parents.any():
                    continue
                if gates.is_and:
                    for j in range(gates.children.shape[1]):
                        np.logical_or.at(reached, gates.children[:, j], parents)
                    continue
                picked = choose(values[gates.children], values[gates.nodes], rows)
                for j in range(gates.children.shape[1]):
                    np.logical_or.at(reached, gates.children[:, j], parents & (picked == j))
        models = np.zeros((rows, self.num_vars), dtype=bool)
        models[:, self.vars[self._pos]] = reached[self._pos].T
        return models

    def _downward(self, values: np.ndarray, root: int) -> np.ndarray:
        """The flow of every node: the share of the root's models that pass through it.

        In a deterministic, decomposable circuit every model of an AND passes
        through each of its children, and a model of an OR through exactly one,
        in proportion to the child's value.  Shares lie in [0, 1], so they are
        kept in linear space; the flow of a positive literal is its variable's
        marginal.  (Shares below 1e-308 of the root's count flush to 0.)
        """
        flow = np.zeros(values.shape)
        flow[root] = 1.0
        for group in self._incoming:
            if len(group.single_from_and):
                flow[group.single_from_and.children] = flow[group.single_from_and.parents]
            if len(group.single_from_or):
                flow[group.single_from_or.children] = _or_flow(values, flow,
                                                               group.single_from_or)
            if len(group.shared_children):
                edges = np.empty((group.shared_edges, *flow.shape[1:]))
                edges[group.shared_and_at] = flow[group.shared_from_and.parents]
                edges[group.shared_or_at] = _or_flow(values, flow, group.shared_from_or)
                flow[group.shared_children] = np.add.reduceat(edges, group.offsets, axis=0)
            flow[root] = 1.0
        return flow


Choose = Callable[[np.ndarray, np.ndarray, int], np.ndarray]
"""Picks a child per OR and row: (OR gates, children, rows) child values, (gates, rows)
the ORs' values, the number of rows -> (gates, rows) positions among the children."""


def _argmax(block: np.ndarray, parents: np.ndarray, rows: int) -> np.ndarray:
    picked: np.ndarray = np.argmax(block, axis=1)
    return picked


def _draw(block: np.ndarray, parents: np.ndarray, rows: int,
          rng: np.random.Generator) -> np.ndarray:
    """A child per gate and row, each with the probability of its share of the gate's count."""
    shares = np.exp(block - parents[:, None, :])
    bounds = np.cumsum(shares, axis=1)
    u = rng.random((len(block), rows)) * bounds[:, -1, :]
    picked: np.ndarray = np.minimum((bounds < u[:, None, :]).sum(axis=1), block.shape[1] - 1)
    return picked


def _or_flow(values: np.ndarray, flow: np.ndarray, edges: _Edges) -> np.ndarray:
    """What edges from ORs pass on: the parent's flow times exp(child - parent)."""
    shares: np.ndarray = flow[edges.parents] * np.exp(values[edges.children]
                                                      - values[edges.parents])
    return shares
