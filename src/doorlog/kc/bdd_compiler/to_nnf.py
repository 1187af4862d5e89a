"""BDD roots as smooth d-DNNF, the form every circuit flattens to.

A decision node on ``x`` becomes ``(¬x ∧ low) ∨ (x ∧ high)``: deterministic
(the two sides disagree on ``x``) and decomposable (``x`` is above both
children).  Smoothness needs every skipped variable ``k`` of an edge
conjoined as ``x_k ∨ ¬x_k``; these come as shared blocks of a segment tree
over the variables (:mod:`doorlog.kc.bdd.segments`), so a long skip costs
O(log n) edges, not O(n).
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Sequence

from doorlog.errors import InvalidArgument
from doorlog.kc.bdd import BDD
from doorlog.kc.bdd.segments import tiling, tree_size
from doorlog.kc.nnf import NNF


def bdd_to_nnf(bdd: BDD, roots: dict[str, int], num_vars: int,
               levels: Sequence[int] | None = None) -> tuple[NNF, dict[str, int]]:
    """Smooth d-DNNF of BDD roots over the variables ``0 .. num_vars - 1``.

    ``levels[k]`` is the BDD level of variable ``k`` (increasing; by default
    ``k``); other levels (a compiler's auxiliary variables) must not occur
    in the roots.
    """
    levels = list(range(num_vars)) if levels is None else list(levels)
    variable_at = {level: k for k, level in enumerate(levels)}

    def variables_above(level: int) -> int:
        return bisect.bisect_left(levels, level)

    nnf = NNF()
    smooth = _Smoothing(nnf, num_vars)
    signed = _signed_nodes(bdd, roots.values())
    image = {bdd.false: nnf.false, bdd.true: nnf.true}
    positive = [nnf.literal(k, True) for k in range(num_vars)]
    negative = [nnf.literal(k, False) for k in range(num_vars)]
    level_of = bdd.level
    for u in sorted(signed, key=level_of, reverse=True):
        level, low, high = bdd.succ(u)
        k = variable_at.get(level)
        if k is None:
            raise InvalidArgument("A root depends on a BDD level outside the formula's variables")
        image[u] = nnf.disjoin([
            nnf.conjoin([negative[k], smooth(k + 1, variables_above(level_of(low))),
                         image[low]]),
            nnf.conjoin([positive[k], smooth(k + 1, variables_above(level_of(high))),
                         image[high]])])
    return nnf, {name: nnf.conjoin([smooth(0, variables_above(level_of(u))), image[u]])
                 if u != bdd.false else nnf.false for name, u in roots.items()}


def _signed_nodes(bdd: BDD, roots: Iterable[int]) -> set[int]:
    """Every non-terminal signed node reachable from ``roots``."""
    seen: set[int] = set()
    stack = [u for u in roots if u > bdd.true]
    while stack:
        u = stack.pop()
        if u not in seen:
            seen.add(u)
            stack.extend(v for v in (bdd.low(u), bdd.high(u)) if v > bdd.true)
    return seen


class _Smoothing:
    """``AND(x_k ∨ ¬x_k for k in a..b-1)`` built from shared segment-tree blocks."""

    def __init__(self, nnf: NNF, num_vars: int):
        self.nnf = nnf
        self.size = tree_size(num_vars)
        self.num_vars = num_vars
        self._blocks: dict[int, int] = {}
        self._ranges: dict[tuple[int, int], int] = {}

    def __call__(self, a: int, b: int) -> int:
        b = min(b, self.num_vars)
        if b - a <= 0:
            return self.nnf.true
        node = self._ranges.get((a, b))
        if node is None:
            node = self._ranges[(a, b)] = self.nnf.conjoin(
                [self._block(i) for i in tiling(a, b, self.size)])
        return node

    def _block(self, index: int) -> int:
        node = self._blocks.get(index)
        if node is None:
            if index >= self.size:
                k = index - self.size
                node = self.nnf.disjoin([self.nnf.literal(k, True), self.nnf.literal(k, False)])
            else:
                node = self.nnf.conjoin([self._block(2 * index), self._block(2 * index + 1)])
            self._blocks[index] = node
        return node
