"""The two hot loops of :mod:`doorlog.kc.bdd`: iterative AND and ITE.

Both are Shannon expansions driven by an explicit stack instead of Python
recursion, over the manager's tables: parallel lists ``var``, ``lo``, ``hi``
(node id ``2 * index + complement``; index 0 is the terminal, ``false == 0``,
``true == 1``) and the unique table ``(level, lo, hi) -> index``.  New nodes
follow the canonical form of the manager: ``lo == hi`` is never stored and a
stored low edge is never complemented.

The stack holds three kinds of frame, told apart by their first field:

- ``(f, g)`` with ``f >= 2``: a subproblem still to solve (the tuple is also
  its cache key);
- ``(~v, key)``, negative first field: pop the high and then the low result,
  build the node at level ``v`` and cache it under ``key``;
- ``(0, r)``: a result already known when its parent was expanded, emitted in
  its turn so that results always arrive in (low, high) order.

A child that is terminal or already cached never gets a frame of its own, and
a node whose two children are both known is built on the spot.

>>> var, lo, hi, unique = [2, 0, 1], [0, 0, 0], [0, 1, 1], {(0, 0, 1): 1, (1, 0, 1): 2}
>>> r, hits, misses = and_loop(var, lo, hi, unique, {}, 2, 4)   # x0 AND x1
>>> (var[r >> 1], lo[r >> 1], hi[r >> 1]), misses
((0, 0, 4), 1)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

NO_LIMIT = 1 << 62


class NodeLimitExceeded(Exception):
    """A manager grew past its ``node_limit``; the caller may retry another way."""


def _over(limit: int) -> NodeLimitExceeded:
    return NodeLimitExceeded(f"more than {limit} BDD nodes")


def _room(var: list[int], limit: int) -> int:
    """The subproblems an operation may solve within ``limit``: the nodes not yet made.

    Each solved subproblem adds a computed-table entry and at most one node,
    so counting them bounds an operation's time and the table it fills, which
    nodes alone do not: one AND over a big cyclic system solved millions of
    subproblems into a few hundred thousand nodes.  (Entries of earlier
    operations are bounded by the manager's ``cache_limit`` instead.)
    """
    return limit - len(var)


def make_node(var: list[int], lo: list[int], hi: list[int],
              unique: dict[tuple[int, int, int], int], v: int, low: int, high: int,
              limit: int = NO_LIMIT) -> int:
    """The unique node ``v ? high : low``: reduced, its low edge regular.

    Raises ``NodeLimitExceeded`` if it would be the ``limit``-th node.
    (``and_loop`` inlines this: it is the hottest loop.)
    """
    if low == high:
        return low
    c = low & 1
    nk = (v, low ^ c, high ^ c)
    r = unique.get(nk)
    if r is None:
        r = len(var)
        if r >= limit:
            raise _over(limit)
        var.append(v)
        lo.append(low ^ c)
        hi.append(high ^ c)
        unique[nk] = r
    return (r << 1) | c


def and_loop(
    var: list[int],
    lo: list[int],
    hi: list[int],
    unique: dict[tuple[int, int, int], int],
    cache: dict[tuple[int, int], int],
    f_in: int,
    g_in: int,
    limit: int = NO_LIMIT,
) -> tuple[int, int, int]:
    """``(f AND g, cache hits, cache misses)`` for non-trivial ``2 <= f < g``.

    Raises ``NodeLimitExceeded`` before the nodes and the subproblems it
    solves number ``limit`` together (see :func:`_room`).
    """
    hits = misses = 0
    room = _room(var, limit)
    stack: list[tuple[int, Any]] = [(f_in, g_in)]
    push, pop = stack.append, stack.pop
    results: list[int] = []
    emit, take = results.append, results.pop
    get = cache.get
    while stack:
        key = pop()
        f, g = key
        if f < 0:  # build frame: f == ~v, g is the cache key
            high = take()
            low = take()
            v = ~f
        elif f == 0:  # a known result, in its turn
            emit(g)
            continue
        else:  # a subproblem
            r = get(key)
            if r is not None:
                hits += 1
                emit(r)
                continue
            misses += 1
            if misses > room:
                raise _over(limit)
            i = f >> 1
            j = g >> 1
            v = var[i]
            vg = var[j]
            if v < vg:
                c = f & 1
                f0 = lo[i] ^ c
                f1 = hi[i] ^ c
                g0 = g1 = g
            elif vg < v:
                v = vg
                c = g & 1
                g0 = lo[j] ^ c
                g1 = hi[j] ^ c
                f0 = f1 = f
            else:
                c = f & 1
                f0 = lo[i] ^ c
                f1 = hi[i] ^ c
                c = g & 1
                g0 = lo[j] ^ c
                g1 = hi[j] ^ c
            # Each child (written out for low and high: a function call per child
            # would slow the hottest loop): normalise, try terminals and the cache;
            # ``low`` / ``high`` stay -1 if the child needs a frame of its own.
            if f0 > g0:
                f0, g0 = g0, f0
            if f0 <= 1:
                low = g0 if f0 else 0
            elif f0 == g0:
                low = f0
            elif f0 ^ 1 == g0:
                low = 0
            else:
                k0 = (f0, g0)
                low = get(k0, -1)
                hits += low >= 0
            if f1 > g1:
                f1, g1 = g1, f1
            if f1 <= 1:
                high = g1 if f1 else 0
            elif f1 == g1:
                high = f1
            elif f1 ^ 1 == g1:
                high = 0
            else:
                k1 = (f1, g1)
                high = get(k1, -1)
                hits += high >= 0
            if low < 0 or high < 0:
                push((~v, key))
                push(k1 if high < 0 else (0, high))
                if low < 0:
                    push(k0)
                else:
                    emit(low)
                continue
            g = key
        # Build the node (v, low, high): reduced, low edge regular, unique.
        if low == high:
            r = low
        else:
            c = low & 1
            if c:
                low ^= 1
                high ^= 1
            nk = (v, low, high)
            r = unique.get(nk)
            if r is None:   # within ``limit``: each miss makes at most one node
                r = len(var)
                var.append(v)
                lo.append(low)
                hi.append(high)
                unique[nk] = r
            r = (r << 1) | c
        cache[g] = r
        emit(r)
    return results[0], hits, misses


def ite_loop(
    var: list[int],
    lo: list[int],
    hi: list[int],
    unique: dict[tuple[int, int, int], int],
    cache: dict[tuple[int, int, int], int],
    f_in: int,
    g_in: int,
    h_in: int,
    limit: int = NO_LIMIT,
) -> tuple[int, int, int]:
    """``(ite(f, g, h), cache hits, cache misses)`` with normalised triples.

    Each triple is normalised before lookup (``f`` and ``g`` regular, the
    output complement carried in the build frame ``(~v, key, neg)``), so
    equivalent calls share one cache entry.  Less hot than AND: one frame per
    subproblem, no look-ahead.
    """
    hits = misses = 0
    room = _room(var, limit)
    stack: list[tuple[int, Any, int]] = [(f_in, g_in, h_in)]
    push, pop = stack.append, stack.pop
    results: list[int] = []
    emit, take = results.append, results.pop
    while stack:
        f, g, h = pop()
        if f < 0:  # build frame (~v, key, output complement)
            high = take()
            low = take()
            r = cache[g] = make_node(var, lo, hi, unique, ~f, low, high, limit)
            emit(r ^ h)
            continue
        if f <= 1:
            emit(g if f else h)
            continue
        if g == f:
            g = 1
        elif g == f ^ 1:
            g = 0
        if h == f:
            h = 0
        elif h == f ^ 1:
            h = 1
        if g == h:
            emit(g)
            continue
        if g <= 1 and h <= 1:  # (g, h) is (1, 0) or (0, 1)
            emit(f if g else f ^ 1)
            continue
        if f & 1:
            f ^= 1
            g, h = h, g
        neg = g & 1
        if neg:
            g ^= 1
            h ^= 1
        key = (f, g, h)
        hit = cache.get(key)
        if hit is not None:
            hits += 1
            emit(hit ^ neg)
            continue
        misses += 1
        if misses > room:
            raise _over(limit)
        i, j, k = f >> 1, g >> 1, h >> 1
        v = min(var[i], var[j], var[k])
        f0, f1 = (lo[i], hi[i]) if var[i] == v else (f, f)
        g0, g1 = (lo[j], hi[j]) if var[j] == v else (g, g)
        if var[k] == v:
            c = h & 1
            h0, h1 = lo[k] ^ c, hi[k] ^ c
        else:
            h0 = h1 = h
        push((~v, key, neg))
        push((f1, g1, h1))
        push((f0, g0, h0))
    return results[0], hits, misses


def compose_loop(
    var: list[int],
    lo: list[int],
    hi: list[int],
    unique: dict[tuple[int, int, int], int],
    f_in: int,
    level: int,
    g_in: int,
    ite: Callable[[int, int, int], int],
    limit: int = NO_LIMIT,
) -> int:
    """``f[x := g]`` for the variable ``x`` at ``level``.

    One pass over the pairs ``(f, g)`` above ``x``, splitting on the top
    variable of either; a node of ``f`` at ``x`` becomes ``ite(g, high,
    low)``, and parts of ``f`` below ``x`` stay as they are.  Unlike
    ``ite(g, f|x=1, f|x=0)`` it never builds the two cofactors of all of
    ``f``.  ``ite`` is the manager's ITE; the cache is this call's own,
    since its entries hold only for this ``x`` and ``g``.
    """
    cache: dict[tuple[int, int], int] = {}
    stack: list[tuple[int, int, Any]] = [(0, f_in, g_in)]
    push, pop = stack.append, stack.pop
    results: list[int] = []
    emit, take = results.append, results.pop
    while stack:
        build, f, g = pop()
        if build:  # (1, v, (key, output complement))
            high = take()
            low = take()
            key, neg = g
            r = cache[key] = make_node(var, lo, hi, unique, f, low, high, limit)
            emit(r ^ neg)
            continue
        neg = f & 1
        f ^= neg
        i = f >> 1
        v = var[i]
        if v > level:  # f (or the terminal) does not depend on x
            emit(f ^ neg)
            continue
        key = (f, g)
        hit = cache.get(key)
        if hit is not None:
            emit(hit ^ neg)
            continue
        if v == level:
            r = cache[key] = ite(g, hi[i], lo[i])
            emit(r ^ neg)
            continue
        j = g >> 1
        vg = var[j]
        top = v if v < vg else vg
        f0, f1 = (lo[i], hi[i]) if v == top else (f, f)
        if vg == top:
            c = g & 1
            g0, g1 = lo[j] ^ c, hi[j] ^ c
        else:
            g0 = g1 = g
        push((1, top, (key, neg)))
        push((0, f1, g1))
        push((0, f0, g0))
    return results[0]
