"""Segment trees over BDD levels: which blocks tile a range.

A bottom-up segment tree over ``size`` leaves (a power of two) numbers the
leaf of level ``k`` ``size + k`` and the parent of node ``i`` ``i // 2``.
Any range of levels is exactly tiled by O(log size) nodes, so a product or a
conjunction over a long range of skipped levels costs O(log n), not O(n).
Weighted counting (:class:`~.wmc.GapProducts`) and smoothing a BDD into
d-DNNF (:func:`doorlog.kc.bdd_compiler.bdd_to_nnf`) both tile with it.

>>> tree_size(5)
8
>>> tiling(1, 6, 8)      # levels 1..5: leaf 9 (level 1), node 5 (2, 3), node 6 (4, 5)
[9, 5, 6]
"""

from __future__ import annotations


def tree_size(leaves: int) -> int:
    """The smallest power of two that is at least ``leaves`` (1 for none)."""
    size = 1
    while size < leaves:
        size <<= 1
    return size


def tiling(a: int, b: int, size: int) -> list[int]:
    """The tree nodes whose leaves exactly tile levels ``a .. b-1`` (``size`` leaves)."""
    blocks: list[int] = []
    a += size
    b += size
    while a < b:
        if a & 1:
            blocks.append(a)
            a += 1
        if b & 1:
            b -= 1
            blocks.append(b)
        a >>= 1
        b >>= 1
    return blocks
