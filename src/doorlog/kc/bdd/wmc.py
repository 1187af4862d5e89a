"""Weighted model counting on complement-edge BDDs, without division.

All functions read a manager's three parallel lists ``var``, ``lo``, ``hi``
(see :mod:`doorlog.kc.bdd`): node id ``s = 2 * i + c``; its cofactors are
``lo[i] ^ c`` and ``hi[i] ^ c``; index 0 is the terminal, whose level ``var[0]``
equals the number of variables ``n``.

The value of a signed node ``s`` at level ``v`` is its weighted count over the
variables ``v .. n - 1``.  Both polarities of a node are computed from their own
children (``NOT f`` is never ``Z - f``), so no subtraction can cancel.  An edge
from level ``v`` to a child at level ``c`` skips the variables ``v+1 .. c-1``;
each skipped variable ``k`` contributes ``f_k = w_false[k] + w_true[k]``.  Gap
products come from a product segment tree (:class:`GapProducts`), never from a
quotient of prefix products: only nonnegative numbers are added and multiplied,
so there is no cancellation, no 0/0, and zero weights give exact zeros.  A zero
factor is tested before a term's other factors are multiplied in, so a gap
product that overflows to inf next to a zero weight yields 0, not nan.

Every pass is one loop over an explicit stack.  The arithmetic lives only in
:func:`_upward` and :func:`gradient`, so a scaled or log-space semiring can be
added by replacing those two loops.

>>> var, lo, hi = [1, 0], [0, 0], [0, 1]   # n = 1; node 2 is the variable x0
>>> wmc_many(var, lo, hi, [2, 3, 1], [0.25], [0.5])
[0.5, 0.25, 0.75]
"""

from __future__ import annotations

from collections.abc import Sequence

from .segments import tiling, tree_size


class GapProducts:
    """Products of ``f_k = w_false[k] + w_true[k]`` over ranges of levels.

    A bottom-up segment tree (:mod:`.segments`): ``tree[size + k] = f_k`` and each inner node is
    the product of its two children.  :meth:`product` multiplies O(log n)
    blocks (memoised per range); :meth:`exclusive_sums` spreads weighted ranges
    back to single levels with ``prod_{j != k} f_j`` factors, for gradients.

    >>> gp = GapProducts([2.0, 3.0, 0.0, 5.0])
    >>> gp.product(0, 2), gp.product(1, 4), gp.product(3, 3)
    (6.0, 0.0, 1.0)
    >>> gp.exclusive_sums({(0, 2): 1.0})
    [3.0, 2.0, 0.0, 0.0]
    """

    def __init__(self, factors: Sequence[float]) -> None:
        n = len(factors)
        size = tree_size(n)
        tree = [1.0] * (2 * size)
        tree[size : size + n] = factors
        for node in range(size - 1, 0, -1):
            tree[node] = tree[2 * node] * tree[2 * node + 1]
        self.n = n
        self.size = size
        self.tree = tree
        self._memo: dict[tuple[int, int], float] = {}

    def product(self, a: int, b: int) -> float:
        """``prod(f_k for k in range(a, b))``; 1.0 for an empty range."""
        if b - a <= 1:
            return self.tree[self.size + a] if b > a else 1.0
        key = (a, b)
        r = self._memo.get(key)
        if r is None:
            r = 1.0
            tree = self.tree
            for node in tiling(a, b, self.size):
                r *= tree[node]
            self._memo[key] = r
        return r

    def exclusive_sums(self, flows: dict[tuple[int, int], float]) -> list[float]:
        """``out[k] = sum(F * prod(f_j for j in range(a, b) if j != k))``.

        Summed over the ``(a, b) -> F`` entries with ``a <= k < b``: the
        derivative of ``F * product(a, b)`` with respect to each ``f_k``.  Each
        range adds to its O(log n) blocks times the other blocks' product; one
        top-down sweep then pushes block sums to leaves times sibling products.
        """
        tree = self.tree
        acc = [0.0] * len(tree)
        for (a, b), flow in flows.items():
            if flow == 0.0 or b <= a:
                continue
            blocks = tiling(a, b, self.size)
            m = len(blocks)
            prefix = [1.0] * (m + 1)
            for t in range(m):
                prefix[t + 1] = prefix[t] * tree[blocks[t]]
            suffix = 1.0
            for t in range(m - 1, -1, -1):
                acc[blocks[t]] += flow * prefix[t] * suffix
                suffix *= tree[blocks[t]]
        for node in range(1, self.size):
            x = acc[node]
            if x:
                acc[2 * node] += x * tree[2 * node + 1]
                acc[2 * node + 1] += x * tree[2 * node]
        return acc[self.size : self.size + self.n]


def _upward(
    var: list[int],
    lo: list[int],
    hi: list[int],
    roots: Sequence[int],
    w0: Sequence[float],
    w1: Sequence[float],
    gaps: GapProducts,
) -> tuple[dict[int, float], list[int]]:
    """Values of all signed nodes below ``roots`` and their children-first order.

    Iterative post-order: a popped ``s >= 0`` is entered (its exit marker
    ``~s`` and its two children are pushed), a popped ``~s`` is evaluated.
    """
    val: dict[int, float] = {0: 0.0, 1: 1.0}
    order: list[int] = []
    gap = gaps.product
    tree, size = gaps.tree, gaps.size
    stack = [s for s in roots if s > 1]
    push, pop = stack.append, stack.pop
    while stack:
        s = pop()
        if s < 0:
            s = ~s
            i = s >> 1
            c = s & 1
            v = var[i]
            low = lo[i] ^ c
            high = hi[i] ^ c
            # Low and high are written out alike on purpose (hot loop, no calls).
            # A zero factor is applied first, so 0 * (overflowed gap) is never nan.
            x = val[low]
            a = w0[v]
            if x and a:
                d = var[low >> 1] - v
                if d == 2:
                    x *= tree[size + v + 1]
                elif d > 2:
                    x *= gap(v + 1, v + d)
                x *= a
            else:
                x = 0.0
            y = val[high]
            a = w1[v]
            if y and a:
                d = var[high >> 1] - v
                if d == 2:
                    y *= tree[size + v + 1]
                elif d > 2:
                    y *= gap(v + 1, v + d)
                y *= a
            else:
                y = 0.0
            val[s] = x + y
            order.append(s)
            continue
        if s in val:
            continue
        push(~s)
        i = s >> 1
        c = s & 1
        push(lo[i] ^ c)
        push(hi[i] ^ c)
    return val, order


def _factors(w0: Sequence[float], w1: Sequence[float]) -> list[float]:
    """``w_false + w_true`` per variable."""
    return [a + b for a, b in zip(w0, w1, strict=True)]


def wmc_many(
    var: list[int],
    lo: list[int],
    hi: list[int],
    roots: Sequence[int],
    w0: Sequence[float],
    w1: Sequence[float],
) -> list[float]:
    """Weighted counts of ``roots`` over all ``n = var[0]`` variables."""
    gaps = GapProducts(_factors(w0, w1))
    val, _ = _upward(var, lo, hi, roots, w0, w1, gaps)
    return [val[s] * gaps.product(0, var[s >> 1]) if val[s] else 0.0 for s in roots]


def gradient(
    var: list[int],
    lo: list[int],
    hi: list[int],
    root: int,
    w0: Sequence[float],
    w1: Sequence[float],
) -> tuple[float, list[float], list[float]]:
    """``(W, dW/dw_false, dW/dw_true)`` for ``W = wmc(root)``: reverse mode.

    ``adj[s]`` is dW/d val[s], pushed parent-to-child in reverse post-order.
    Skipped variables receive ``flow * prod(other gap factors)`` through
    :meth:`GapProducts.exclusive_sums`; both of their derivatives are equal.
    Since W is multilinear, ``w_true[i] * dW/dw_true[i] = wmc(root AND x_i)``.
    """
    n = var[0]
    gaps = GapProducts(_factors(w0, w1))
    gap = gaps.product
    val, order = _upward(var, lo, hi, [root], w0, w1, gaps)
    top = var[root >> 1]
    total = val[root] * gap(0, top) if val[root] else 0.0
    g0 = [0.0] * n
    g1 = [0.0] * n
    flows: dict[tuple[int, int], float] = {}
    if top > 0 and val[root]:
        flows[(0, top)] = val[root]
    adj: dict[int, float] = {root: gap(0, top)}
    for s in reversed(order):
        a = adj.pop(s, 0.0)
        if not a:
            continue
        i = s >> 1
        c = s & 1
        v = var[i]
        low = lo[i] ^ c
        high = hi[i] ^ c
        x, y = val[low], val[high]
        lv, hv = var[low >> 1], var[high >> 1]
        gl, gh = gap(v + 1, lv), gap(v + 1, hv)
        wl, wh = w0[v], w1[v]
        # Zero factors are tested first, as in _upward, so no 0 * inf.
        if x:
            g0[v] += a * x * gl
            if wl and lv > v + 1:
                key = (v + 1, lv)
                flows[key] = flows.get(key, 0.0) + a * wl * x
        if y:
            g1[v] += a * y * gh
            if wh and hv > v + 1:
                key = (v + 1, hv)
                flows[key] = flows.get(key, 0.0) + a * wh * y
        if wl and gl and low > 1:
            adj[low] = adj.get(low, 0.0) + a * wl * gl
        if wh and gh and high > 1:
            adj[high] = adj.get(high, 0.0) + a * wh * gh
    for k, extra in enumerate(gaps.exclusive_sums(flows)):
        if extra:
            g0[k] += extra
            g1[k] += extra
    return total, g0, g1


def count_models(var: list[int], lo: list[int], hi: list[int], root: int, n: int) -> int:
    """Exact model count of ``root`` over variables ``0 .. n-1`` with Python ints.

    The terminal is taken to sit at level ``n`` (the caller checks the support).

    >>> count_models([1, 0], [0, 0], [0, 1], 3, 1)   # NOT x0 over one variable
    1
    """

    def level(s: int) -> int:
        return var[s >> 1] if s > 1 else n

    cnt: dict[int, int] = {0: 0, 1: 1}
    stack = [root]
    while stack:
        s = stack.pop()
        if s < 0:
            s = ~s
            i, c = s >> 1, s & 1
            v = var[i]
            low, high = lo[i] ^ c, hi[i] ^ c
            cnt[s] = (cnt[low] << (level(low) - v - 1)) + (cnt[high] << (level(high) - v - 1))
            continue
        if s in cnt:
            continue
        stack.append(~s)
        stack.append(lo[s >> 1] ^ (s & 1))
        stack.append(hi[s >> 1] ^ (s & 1))
    return cnt[root] << level(root)
