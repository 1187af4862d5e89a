"""BDDs evaluated in any commutative semiring, and walks down the evaluated BDD.

Over the manager's lists ``var``, ``lo``, ``hi`` (see :mod:`.wmc` for the
layout): the value of a signed node at level ``v`` is ``plus`` of its two
branches, a branch being ``times`` of the literal's value, the factors of
the levels the edge skips, and the child's value.  A skipped level ``k``
contributes ``factors[k]`` (normally ``plus(neg[k], pos[k])``; a level no
result mentions, such as a compiler's auxiliary variable, gives ``one``).
``plus`` may differ per level: maximising over the top levels and summing
over the rest is how a BDD whose top levels are the MAP variables answers
MAP (:func:`max_path`).

The semiring is duck-typed (``plus``, ``times``, ``one``, ``zero``): this
package imports nothing outside itself.  Walks down an evaluation:

- :func:`max_path`: the argmax branch at every node (MPE and MAP), ties to true;
- :func:`sample_paths`: random paths, each branch drawn in proportion to its
  value (exact samples of the models, when the values are log weighted counts);
- :func:`best_paths`: all paths to true, most valuable first (values are
  logs, ``plus`` is ``max`` and a skipped level's factor its log total weight:
  a node's value is then the log mass of its heaviest path).

>>> import math
>>> var, lo, hi = [1, 0], [0, 0], [0, 1]   # n = 1; node 2 is x0, node 3 its negation
>>> ev = Evaluation(var, lo, hi, [0.75], [0.25], [1.0], [max], lambda a, b: a * b, 1.0, 0.0)
>>> ev.run([2, 3]); ev.root(2), ev.root(3)
(0.25, 0.75)
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Iterator, Sequence
from random import Random
from typing import Generic, TypeVar

from .wmc import GapProducts

T = TypeVar("T")


class Evaluation(Generic[T]):
    """The values of the signed nodes below some roots, in one semiring."""

    def __init__(self, var: list[int], lo: list[int], hi: list[int], neg: Sequence[T],
                 pos: Sequence[T], factors: Sequence[T], plus: Sequence[Callable[[T, T], T]],
                 times: Callable[[T, T], T], one: T, zero: T) -> None:
        self.var, self.lo, self.hi = var, lo, hi
        self.neg, self.pos, self.plus, self.times = neg, pos, plus, times
        self.gaps: GapProducts[T] = GapProducts(factors, times, one)
        self.values: dict[int, T] = {0: zero, 1: one}

    @property
    def levels(self) -> int:
        """The number of levels (the terminal's level)."""
        return self.var[0]

    def level(self, s: int) -> int:
        return self.var[s >> 1]

    def children(self, s: int) -> tuple[int, int]:
        i, c = s >> 1, s & 1
        return self.lo[i] ^ c, self.hi[i] ^ c

    def branch(self, s: int, positive: bool) -> T:
        """The value of one branch of ``s``: literal, skipped levels, child."""
        v = self.var[s >> 1]
        child = self.children(s)[positive]
        weight = (self.pos if positive else self.neg)[v]
        gap = self.gaps.product(v + 1, self.var[child >> 1])
        return self.times(self.times(weight, gap), self.values[child])

    def root(self, s: int) -> T:
        """The value of ``s`` over every level (the levels above it are skipped)."""
        return self.times(self.gaps.product(0, self.var[s >> 1]), self.values[s])

    def run(self, roots: Sequence[int]) -> None:
        """Evaluate every signed node below ``roots`` (iterative post-order; the
        value of a node is :meth:`branch` of both sides, inlined: this loop is hot)."""
        values, plus, times, gap = self.values, self.plus, self.times, self.gaps.product
        var, lo, hi, neg, pos = self.var, self.lo, self.hi, self.neg, self.pos
        stack = [s for s in roots if s not in values]
        push, pop = stack.append, stack.pop
        while stack:
            s = pop()
            if s < 0:
                s = ~s
                i, c = s >> 1, s & 1
                v, low, high = var[i], lo[i] ^ c, hi[i] ^ c
                values[s] = plus[v](
                    times(times(neg[v], gap(v + 1, var[low >> 1])), values[low]),
                    times(times(pos[v], gap(v + 1, var[high >> 1])), values[high]))
            elif s not in values:
                push(~s)
                i, c = s >> 1, s & 1
                low, high = lo[i] ^ c, hi[i] ^ c
                if low not in values:
                    push(low)
                if high not in values:
                    push(high)


def max_path(ev: Evaluation[float], root: int, upto: int) -> list[bool]:
    """The values of levels ``0 .. upto - 1`` along the best branches from ``root``.

    ``ev`` maximises (its ``plus`` is ``max``) over at least those levels,
    which lie above every level it sums over.  A skipped level takes its
    better literal; ties go to true (as ``problog mpe`` answers ``0.5::x.``),
    so the answer is deterministic.
    """
    values = [False] * upto
    level, s = 0, root
    while True:
        v = min(ev.level(s), upto)
        for k in range(level, v):
            values[k] = ev.pos[k] >= ev.neg[k]
        if v == upto:
            return values
        values[v] = ev.branch(s, True) >= ev.branch(s, False)
        s = ev.children(s)[values[v]]
        level = v + 1


def sample_paths(ev: Evaluation[float], root: int, count: int, rng: Random) -> list[list[bool]]:
    """``count`` random assignments of every level from ``root``, by log values.

    ``ev`` holds natural logs of weighted counts (a log-probability
    semiring), so each branch is drawn with the probability of its share of
    the models below the node, and a skipped level with its literals'
    shares: the assignments are exact samples of the weighted models.
    """
    n = ev.levels
    skip = [_share(ev.pos[k], ev.neg[k]) for k in range(n)]
    high: dict[int, float] = {}
    draw = rng.random
    samples = []
    for _ in range(count):
        values = [False] * n
        level, s = 0, root
        while True:
            v = ev.level(s)
            for k in range(level, v):
                values[k] = draw() < skip[k]
            if v == n:
                break
            p = high.get(s)
            if p is None:
                p = high[s] = _share(ev.branch(s, True), ev.branch(s, False))
            values[v] = draw() < p
            s = ev.children(s)[values[v]]
            level = v + 1
        samples.append(values)
    return samples


def _share(a: float, b: float) -> float:
    """``exp(a) / (exp(a) + exp(b))`` for logs ``a``, ``b`` (0 when both are -inf)."""
    top = max(a, b)
    if top == -math.inf:
        return 0.0
    return math.exp(a - top) / (math.exp(a - top) + math.exp(b - top))


def best_paths(ev: Evaluation[float], root: int) -> Iterator[tuple[float, list[tuple[int, bool]]]]:
    """Every path from ``root`` to true, as (log value, tested levels), best first.

    ``ev`` is in log space with ``max`` for ``plus`` (``times`` adds): a
    node's value is the best completion of a path through it, so a
    best-first search that ranks a partial path by its value so far plus its
    node's value pops complete paths in order.  With the log total weight of
    a level as its factor, a path's value is its mass (its tested literals'
    weights, every level it skips summed out); paths of a BDD are disjoint,
    so their masses sum to the root's count.
    """
    if ev.values.get(root) is None:
        ev.run([root])
    counter = 0  # a tie-breaker: equal values come out in the order they were found
    heap: list[tuple[float, int, float, int, tuple[tuple[int, bool], ...]]] = []
    start = ev.gaps.product(0, ev.level(root))
    if root != 0:
        heap.append((-(start + ev.values[root]), counter, start, root, ()))
    while heap:
        _, _, so_far, s, tested = heapq.heappop(heap)
        if s == 1:
            yield so_far, list(tested)
            continue
        v = ev.level(s)
        for positive in (False, True):
            child = ev.children(s)[positive]
            if child == 0:
                continue
            weight = (ev.pos if positive else ev.neg)[v]
            step = so_far + weight + ev.gaps.product(v + 1, ev.level(child))
            counter += 1
            heapq.heappush(heap, (-(step + ev.values[child]), counter, step, child,
                                  (*tested, (v, positive))))
