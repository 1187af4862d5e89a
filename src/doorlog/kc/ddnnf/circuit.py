"""Top-down d-DNNF compilation (c2d / Dsharp style) behind the ``Circuit`` interface.

The formula becomes CNF (:mod:`.cnf`: Tseitin gates for the atom
definitions, cyclic atom sets broken exactly by proof unfolding or by the
stages of their consequence operator, exactly-one groups, indicator
equivalences).  Every root is the CNF under the root's literals as
assumptions, compiled by exhaustive DPLL with unit propagation, component
decomposition and a component cache (:mod:`.dpll`).  All roots
share one NNF and one cache.  The result is smooth, decomposable and
deterministic over exactly the formula's variables, so counts are read off
the numpy-flattened circuit.
"""

from __future__ import annotations

import numpy as np

from doorlog.kc.circuit import Circuit, CircuitSize, OnLimit, Weights
from doorlog.kc.ddnnf.cnf import DEFAULT_UNFOLD, UnfoldBudget, encode
from doorlog.kc.ddnnf.dpll import SPAN_MIN, DPLLCompiler
from doorlog.kc.formula import Formula
from doorlog.kc.nnf import NNF


class DDNNFCircuit(Circuit):
    """A smooth d-DNNF per root, in one shared hash-consed NNF.

    ``unfold`` bounds the proof unfolding of cycles (:mod:`.cnf`), ``span_min``
    is the span from which the search cuts a component in the middle
    (:mod:`.dpll`); the defaults suit every benchmark family.
    """

    def __init__(self, formula: Formula, node_limit: int | None = None,
                 on_limit: OnLimit | None = None, *,
                 unfold: UnfoldBudget = DEFAULT_UNFOLD, span_min: int = SPAN_MIN):
        super().__init__(formula, node_limit, on_limit)
        self.cnf = encode(formula, unfold)
        self.nnf = NNF()
        compiler = DPLLCompiler(self.cnf, self.nnf, node_limit, on_limit, span_min)
        self.nodes = {name: compiler.compile(lits) for name, lits in self.cnf.roots.items()}

    def wmc(self, root: str, weights: Weights | None = None) -> float:
        w = np.asarray(self.formula.weights if weights is None else weights,
                       dtype=float).reshape(-1, 2)
        return float(self.flat.wmc_batch(w[None, :, 1], w[None, :, 0], root)[0])

    def size(self) -> CircuitSize:
        roots = list(self.nodes.values())
        return CircuitSize(len(self.nnf.below(roots)), self.nnf.edge_count(roots))

    def to_dot(self) -> str:
        return self.nnf.to_dot(self.nodes, [str(label) for label in self.formula.labels])

    def to_nnf(self) -> tuple[NNF, dict[str, int]]:
        return self.nnf, dict(self.nodes)
