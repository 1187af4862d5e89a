"""Reduced ordered BDDs with complement edges: the inner loop of exact inference.

A :class:`BDD` manager owns every node.  Nodes are plain ints, so the engine can
store them in lists, dicts and numpy arrays without wrappers:

- a node id is ``2 * index + c``: ``index`` points into three parallel lists
  (variable, low child, high child) and ``c`` is the *complement bit*;
- index 0 is the single terminal, so ``false == 0`` and ``true == 1``;
- negation flips the bit (``u ^ 1``): it is O(1) and a function and its negation
  share all their nodes, which halves the table;
- canonical form: the low child of a stored node is never complemented (``mk``
  moves the bit to the parent), so every Boolean function has exactly one id.

Variables are levels: ``add_var`` declares the next one below all earlier ones,
so the caller chooses the order by the order of declaration.

Every operation and traversal uses an explicit stack, never Python recursion, so
BDDs over thousands of variables are fine.  AND (and OR through De Morgan) and
ITE have computed tables, each cleared when it grows past ``cache_limit`` entries
(checked when a top-level operation starts, so one huge operation may overshoot)
or on :meth:`BDD.clear_cache`.  Nodes carry no reference counts; free the dead
ones explicitly with :meth:`BDD.collect`, which compacts the table.

``node_limit`` bounds the nodes plus the subproblems the running operation
solves (one huge operation can fill its computed table over few nodes).  Reaching it
stops the operation with :class:`~.apply.NodeLimitExceeded`, unless
``on_limit`` raises the limit: then the operation runs again and finds its
finished subproblems in the computed and unique tables, so a caller can pause
a big compilation, try something else, and go on with little lost.

>>> bdd = BDD()
>>> x, y = bdd.var(bdd.add_var("x")), bdd.var(bdd.add_var("y"))
>>> f = bdd.apply_or(x, y)
>>> f == bdd.negate(bdd.apply_and(bdd.negate(x), bdd.negate(y)))
True
>>> bdd.apply_or(f, bdd.negate(f)) == bdd.true
True
>>> bdd.sat_count(f, 2), bdd.wmc(f, [(0.7, 0.3), (0.6, 0.4)])
(3, 0.58)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, TypeVar

from . import apply, walk, wmc
from .evaluate import Evaluation

T = TypeVar("T")

FALSE = 0
TRUE = 1

DEFAULT_CACHE_LIMIT = 1 << 20

_BINARY_OPS = {"and", "or", "xor", "equiv", "implies", "nand", "nor"}


class BDD:
    """A manager of reduced ordered BDD nodes (see the module docstring).

    >>> bdd = BDD()
    >>> a = bdd.var(bdd.add_var())
    >>> bdd.apply_and(a, bdd.true) == a, bdd.apply_and(a, bdd.negate(a))
    (True, 0)
    """

    def __init__(self, cache_limit: int = DEFAULT_CACHE_LIMIT,
                 node_limit: int | None = None,
                 on_limit: Callable[[int], int | None] | None = None) -> None:
        # Index 0 is the terminal; its "variable" is the level below all variables
        # (kept equal to the number of variables so level arithmetic works).
        self._var: list[int] = [0]
        self._lo: list[int] = [FALSE]
        self._hi: list[int] = [FALSE]
        self._unique: dict[tuple[int, int, int], int] = {}
        self._and_cache: dict[tuple[int, int], int] = {}
        self._ite_cache: dict[tuple[int, int, int], int] = {}
        self._names: list[str] = []
        self._var_nodes: list[int] = []
        self.cache_limit = cache_limit
        self.node_limit = node_limit
        self.on_limit = on_limit
        """Called with ``node_limit`` when the table reaches it: returns a higher
        limit (None: no limit) to go on, or raises to stop."""
        self._hits = 0
        self._misses = 0

    # ------------------------------------------------------------------ variables

    true = TRUE
    false = FALSE

    @property
    def num_vars(self) -> int:
        """Number of declared variables (also the level of the terminal)."""
        return len(self._names)

    def add_var(self, name: str | None = None) -> int:
        """Declare a new variable below all existing ones and return its index.

        >>> bdd = BDD()
        >>> bdd.add_var("rain"), bdd.add_var()
        (0, 1)
        >>> bdd.var_name(1)
        'x1'
        """
        index = len(self._names)
        self._names.append(f"x{index}" if name is None else name)
        self._var[0] = index + 1
        self._var_nodes.append(apply.make_node(  # never refused by ``node_limit``
            self._var, self._lo, self._hi, self._unique, index, FALSE, TRUE))
        return index

    def var(self, index: int) -> int:
        """The node of the positive literal of variable ``index``."""
        return self._var_nodes[index]

    def var_name(self, index: int) -> str:
        """The name given to variable ``index`` (``x<i>`` by default)."""
        return self._names[index]

    # ---------------------------------------------------------------- inspection

    def level(self, u: int) -> int:
        """Variable tested at the root of ``u`` (``num_vars`` for constants)."""
        return self._var[u >> 1]

    def evaluation(self, neg: Sequence[T], pos: Sequence[T], factors: Sequence[T],
                   plus: Sequence[Callable[[T, T], T]], times: Callable[[T, T], T],
                   one: T, zero: T) -> Evaluation[T]:
        """An empty :class:`~.evaluate.Evaluation` over this manager's nodes (per level:
        literal values, skipped-level factors and ``plus``); its ``run`` fills it."""
        return Evaluation(self._var, self._lo, self._hi, neg, pos, factors, plus, times,
                          one, zero)

    def low(self, u: int) -> int:
        """Cofactor of ``u`` with its top variable false."""
        return self._lo[u >> 1] ^ (u & 1)

    def high(self, u: int) -> int:
        """Cofactor of ``u`` with its top variable true."""
        return self._hi[u >> 1] ^ (u & 1)

    def succ(self, u: int) -> tuple[int, int, int]:
        """``(level, low, high)`` of ``u``, as in the ``dd`` package."""
        i, c = u >> 1, u & 1
        return self._var[i], self._lo[i] ^ c, self._hi[i] ^ c

    def _mk(self, v: int, lo: int, hi: int) -> int:
        """The unique node ``v ? hi : lo`` (reduced, low edge regular), within ``node_limit``."""
        return self._bounded(apply.make_node, self._var, self._lo, self._hi, self._unique,
                             v, lo, hi)

    # ---------------------------------------------------------------- operations

    def negate(self, u: int) -> int:
        """``NOT u`` in O(1): flip the complement bit.

        >>> BDD().negate(BDD.true) == BDD.false
        True
        """
        return u ^ 1

    def apply_and(self, f: int, g: int) -> int:
        """``f AND g``: trivial cases here, the rest in :func:`~doorlog.kc.bdd.apply.and_loop`.

        >>> bdd = BDD(); a, b = bdd.var(bdd.add_var()), bdd.var(bdd.add_var())
        >>> bdd.apply_and(a, b) == bdd.apply_and(b, a), bdd.apply_and(a, bdd.false)
        (True, 0)
        """
        if f > g:
            f, g = g, f
        if f <= 1:
            return FALSE if f == FALSE else g
        if f == g:
            return f
        if f ^ 1 == g:
            return FALSE
        cache = self._and_cache
        if len(cache) > self.cache_limit:
            self.clear_cache()
        r, hits, misses = self._bounded(
            apply.and_loop, self._var, self._lo, self._hi, self._unique, cache, f, g
        )
        self._hits += hits
        self._misses += misses
        return r

    def _bounded(self, loop: Callable[..., T], *args: Any) -> T:
        """``loop(*args, limit)``, run again under each higher limit ``on_limit`` gives.

        A rerun is cheap and exact: the subproblems the stopped run finished
        are in the computed tables, their nodes in the unique table.
        """
        while True:
            limit = apply.NO_LIMIT if self.node_limit is None else self.node_limit
            try:
                return loop(*args, limit)
            except apply.NodeLimitExceeded:
                if self.on_limit is None:
                    raise
                raised = self.on_limit(limit)
                if raised is not None and raised <= limit:
                    raise
                self.node_limit = raised

    def apply_or(self, f: int, g: int) -> int:
        """``f OR g`` as ``NOT (NOT f AND NOT g)``: shares AND's cache."""
        return self.apply_and(f ^ 1, g ^ 1) ^ 1

    def apply_xor(self, f: int, g: int) -> int:
        """``f XOR g`` as ``ite(f, NOT g, g)``."""
        return self.ite(f, g ^ 1, g)

    def apply_equiv(self, f: int, g: int) -> int:
        """``f <-> g``: the negation of XOR."""
        return self.ite(f, g, g ^ 1)

    def apply_implies(self, f: int, g: int) -> int:
        """``f -> g`` as ``NOT (f AND NOT g)``."""
        return self.apply_and(f, g ^ 1) ^ 1

    def apply(self, op: str, u: int, v: int | None = None, w: int | None = None) -> int:
        """Dispatch by name, ``dd`` style: ``not``, binary ops, or ``ite``.

        >>> bdd = BDD(); a = bdd.var(bdd.add_var())
        >>> bdd.apply("xor", a, a), bdd.apply("not", bdd.false)
        (0, 1)
        """
        if op in ("not", "!", "~"):
            return u ^ 1
        if op == "ite":
            if v is None or w is None:
                raise ValueError("ite needs three operands")
            return self.ite(u, v, w)
        if op not in _BINARY_OPS or v is None:
            raise ValueError(f"unknown operator or missing operand: {op!r}")
        if op == "and":
            return self.apply_and(u, v)
        if op == "or":
            return self.apply_or(u, v)
        if op == "xor":
            return self.apply_xor(u, v)
        if op == "equiv":
            return self.apply_equiv(u, v)
        if op == "implies":
            return self.apply_implies(u, v)
        if op == "nand":
            return self.apply_and(u, v) ^ 1
        return self.apply_or(u, v) ^ 1

    def ite(self, f: int, g: int, h: int) -> int:
        """``(f AND g) OR (NOT f AND h)``, iteratively with normalised triples.

        Normalisation (``f`` and ``g`` regular, the output complement carried in
        the frame) lets equivalent calls share one cache entry.

        >>> bdd = BDD(); a, b = bdd.var(bdd.add_var()), bdd.var(bdd.add_var())
        >>> bdd.ite(a, b, bdd.false) == bdd.apply_and(a, b)
        True
        """
        cache = self._ite_cache
        if len(cache) > self.cache_limit:
            self.clear_cache()
        r, hits, misses = self._bounded(
            apply.ite_loop, self._var, self._lo, self._hi, self._unique, cache, f, g, h
        )
        self._hits += hits
        self._misses += misses
        return r

    def conjoin(self, nodes: Iterable[int]) -> int:
        """AND of many operands, combined pairwise in a balanced tree.

        Balancing keeps intermediate BDDs small for independent operands (a
        left fold over a chain re-walks the whole chain at every step).

        >>> bdd = BDD(); xs = [bdd.var(bdd.add_var()) for _ in range(4)]
        >>> bdd.sat_count(bdd.conjoin(xs), 4), bdd.conjoin([])
        (1, 1)
        """
        return self._balanced(list(nodes), self.apply_and, TRUE)

    def disjoin(self, nodes: Iterable[int]) -> int:
        """OR of many operands, balanced like :meth:`conjoin`."""
        return self._balanced([u ^ 1 for u in nodes], self.apply_and, TRUE) ^ 1

    @staticmethod
    def _balanced(items: list[int], op: Callable[[int, int], int], unit: int) -> int:
        """Fold ``items`` with ``op`` pairwise, stopping early at FALSE."""
        if not items:
            return unit
        while len(items) > 1:
            nxt = [op(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
            if len(items) % 2:
                nxt.append(items[-1])
            if FALSE in nxt:
                return FALSE
            items = nxt
        return items[0]

    def restrict(self, u: int, values: Mapping[int, bool]) -> int:
        """Cofactor: substitute constants for the variables in ``values``.

        >>> bdd = BDD(); a, b = bdd.var(bdd.add_var()), bdd.var(bdd.add_var())
        >>> bdd.restrict(bdd.apply_and(a, b), {0: True}) == b
        True
        """
        return walk.restrict(self._var, self._lo, self._hi, self._mk, u, values)

    def compose(self, f: int, level: int, g: int) -> int:
        """``f`` with the function ``g`` substituted for the variable at ``level``.

        >>> bdd = BDD(); a, b, c = (bdd.var(bdd.add_var()) for _ in range(3))
        >>> bdd.compose(bdd.apply_and(a, c), 2, b) == bdd.apply_and(a, b)
        True
        """
        return self._bounded(apply.compose_loop, self._var, self._lo, self._hi,
                             self._unique, f, level, g, self.ite)

    # ---------------------------------------------------------------- traversals

    def evaluate(self, u: int, assignment: Sequence[bool]) -> bool:
        """Value of ``u`` under ``assignment[i]`` for variable ``i`` (one path).

        >>> bdd = BDD(); a = bdd.var(bdd.add_var())
        >>> bdd.evaluate(a, [True]), bdd.evaluate(bdd.negate(a), [True])
        (True, False)
        """
        var, lo_, hi_ = self._var, self._lo, self._hi
        while u > 1:
            i = u >> 1
            u = (hi_[i] if assignment[var[i]] else lo_[i]) ^ (u & 1)
        return u == TRUE

    def support(self, u: int) -> set[int]:
        """Variables that ``u`` depends on.

        >>> bdd = BDD(); a, b = bdd.var(bdd.add_var()), bdd.var(bdd.add_var())
        >>> sorted(bdd.support(bdd.apply_or(a, b))), bdd.support(bdd.true)
        ([0, 1], set())
        """
        var = self._var
        return {var[i] for i in walk.reachable(self._lo, self._hi, [u]) if i}

    def node_count(self, roots: Iterable[int]) -> int:
        """Distinct nodes reachable from ``roots``, the terminal included.

        A function and its negation share all nodes (complement edges).

        >>> bdd = BDD(); a = bdd.var(bdd.add_var())
        >>> bdd.node_count([a, bdd.negate(a)]), bdd.node_count([bdd.true])
        (2, 1)
        """
        return len(walk.reachable(self._lo, self._hi, roots))

    def sat_count(self, u: int, nvars: int | None = None) -> int:
        """Exact number of models of ``u`` over variables ``0 .. nvars - 1``.

        ``nvars`` defaults to all declared variables and must cover the support.

        >>> bdd = BDD(); a = bdd.var(bdd.add_var()); _ = bdd.add_var()
        >>> bdd.sat_count(a), bdd.sat_count(a, 1)
        (2, 1)
        """
        n = self.num_vars if nvars is None else nvars
        if u > 1 and max(self.support(u)) >= n:
            raise ValueError("nvars does not cover the support of u")
        return wmc.count_models(self._var, self._lo, self._hi, u, n)

    # ----------------------------------------------------------- weighted counts

    def wmc(self, u: int, weights: Any) -> float:
        """Weighted model count of ``u`` over ALL declared variables.

        ``weights[i] = (w_false, w_true)``; a variable outside the support adds
        the factor ``w_false + w_true`` (not assumed to be 1).

        >>> bdd = BDD(); a = bdd.var(bdd.add_var()); _ = bdd.add_var()
        >>> bdd.wmc(a, [(1.0, 0.5), (1.0, 2.0)])
        1.5
        """
        return self.wmc_many([u], weights)[0]

    def wmc_many(self, roots: Sequence[int], weights: Any) -> list[float]:
        """:meth:`wmc` of several roots in one pass over their shared nodes."""
        w0, w1 = self._split_weights(weights)
        return wmc.wmc_many(self._var, self._lo, self._hi, list(roots), w0, w1)

    def _split_weights(self, weights: Any) -> tuple[list[float], list[float]]:
        """Two float lists (w_false, w_true) over exactly the declared variables."""
        n = self.num_vars
        if len(weights) < n:
            raise ValueError(f"weights cover {len(weights)} of {n} variables")
        tolist = getattr(weights, "tolist", None)
        rows = tolist() if tolist is not None else weights
        w0 = [float(rows[i][0]) for i in range(n)]
        w1 = [float(rows[i][1]) for i in range(n)]
        return w0, w1

    # ---------------------------------------------------------- housekeeping

    def clear_cache(self) -> None:
        """Empty the computed tables (the unique table, i.e. all nodes, stays)."""
        self._and_cache.clear()
        self._ite_cache.clear()

    def collect(self, roots: Iterable[int]) -> list[int]:
        """Free every node not below ``roots`` (or a variable); return their new ids.

        Node ids are plain ints without reference counts, so garbage collection
        is explicit: all ids not returned here become invalid, and the computed
        tables are cleared.  Call it between phases (e.g. fixpoint iterations).

        >>> bdd = BDD(); a, b = bdd.var(bdd.add_var()), bdd.var(bdd.add_var())
        >>> _ = bdd.apply_or(a, b); f = bdd.apply_and(a, b)
        >>> [f] = bdd.collect([f]); bdd.stats()["nodes"], bdd.sat_count(f)
        (4, 1)
        """
        roots = list(roots)
        var, lo, hi, new_index = walk.compact(
            self._var, self._lo, self._hi, roots + self._var_nodes
        )
        self._var, self._lo, self._hi = var, lo, hi
        self._unique = {(var[i], lo[i], hi[i]): i for i in range(1, len(var))}
        self._var_nodes = [(new_index[u >> 1] << 1) | (u & 1) for u in self._var_nodes]
        self.clear_cache()
        return [(new_index[u >> 1] << 1) | (u & 1) for u in roots]

    def stats(self) -> dict[str, int]:
        """Table sizes and computed-table hit/miss counters since creation."""
        return {
            "nodes": len(self._var),
            "vars": self.num_vars,
            "cache_size": len(self._and_cache) + len(self._ite_cache),
            "cache_limit": self.cache_limit,
            "cache_hits": self._hits,
            "cache_misses": self._misses,
        }

    def to_dot(
        self, roots: Mapping[str, int] | Sequence[int], names: Sequence[str] | None = None
    ) -> str:
        """Graphviz text for ``roots`` (a sequence, or a mapping label -> node).

        ``names`` optionally relabels the variables (default: declared names).
        Low edges are dashed, high edges solid; a complemented edge into a
        decision node is dotted with an ``odot`` head.  Two terminal boxes are
        drawn for readability, although only one is stored.

        >>> bdd = BDD(); a = bdd.var(bdd.add_var("a"))
        >>> 'label="a"' in bdd.to_dot([a]), 'label="q"' in bdd.to_dot({"q": a})
        (True, True)
        """
        return walk.to_dot(self._var, self._lo, self._hi, self._names, roots, names)
