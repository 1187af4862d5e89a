"""Tests of doorlog.kc.bdd against truth tables and brute-force counting.

Formulas are small ASTs over up to 8 variables; a truth table is an int whose
bit ``a`` is the value under assignment ``a`` (variable ``i`` is bit ``i`` of
``a``), so reference semantics are a few big-int bit operations.
"""

from __future__ import annotations

import functools
import itertools
import math
import random

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from doorlog.kc import bdd as bdd_module
from doorlog.kc.bdd import BDD
from doorlog.kc.bdd.wmc import GapProducts

MAX_VARS = 8
SETTINGS = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# ----------------------------------------------------------------------------- formulas


def formulas(nvars: int) -> st.SearchStrategy:
    """ASTs: ("var", i), ("const", b), ("not", a), (op, a, b), ("ite", a, b, c)."""
    leaves = st.one_of(
        st.tuples(st.just("var"), st.integers(0, nvars - 1)),
        st.tuples(st.just("const"), st.booleans()),
    )

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        binary = st.sampled_from(["and", "or", "xor"])
        return st.one_of(
            st.tuples(st.just("not"), children),
            st.tuples(binary, children, children),
            st.tuples(st.just("ite"), children, children, children),
        )

    return st.recursive(leaves, extend, max_leaves=14)


def full_mask(n: int) -> int:
    return (1 << (1 << n)) - 1


def var_mask(i: int, n: int) -> int:
    return sum(1 << a for a in range(1 << n) if (a >> i) & 1)


def table(ast: tuple, n: int) -> int:
    """Truth table of an AST over n variables."""
    kind = ast[0]
    full = full_mask(n)
    if kind == "var":
        return var_mask(ast[1], n)
    if kind == "const":
        return full if ast[1] else 0
    args = [table(a, n) for a in ast[1:]]
    if kind == "not":
        return full ^ args[0]
    if kind == "and":
        return args[0] & args[1]
    if kind == "or":
        return args[0] | args[1]
    if kind == "xor":
        return args[0] ^ args[1]
    f, g, h = args
    return (f & g) | ((full ^ f) & h)


def build(bdd: BDD, ast: tuple) -> int:
    """The BDD of an AST, through the manager's operations."""
    kind = ast[0]
    if kind == "var":
        return bdd.var(ast[1])
    if kind == "const":
        return bdd.true if ast[1] else bdd.false
    args = [build(bdd, a) for a in ast[1:]]
    if kind == "not":
        return bdd.negate(args[0])
    if kind == "and":
        return bdd.apply_and(*args)
    if kind == "or":
        return bdd.apply_or(*args)
    if kind == "xor":
        return bdd.apply_xor(*args)
    return bdd.ite(*args)


def from_table(bdd: BDD, mask: int, n: int) -> int:
    """A differently built BDD: the disjunction of the table's minterms."""
    minterms = []
    for a in range(1 << n):
        if (mask >> a) & 1:
            lits = [bdd.var(i) if (a >> i) & 1 else bdd.negate(bdd.var(i)) for i in range(n)]
            minterms.append(bdd.conjoin(reversed(lits)))
    return bdd.disjoin(minterms)


def bdd_table(bdd: BDD, u: int, n: int) -> int:
    """Truth table of a BDD node by evaluation."""
    mask = 0
    for a in range(1 << n):
        if bdd.evaluate(u, [bool((a >> i) & 1) for i in range(n)]):
            mask |= 1 << a
    return mask


def manager(n: int, cache_limit: int = bdd_module.DEFAULT_CACHE_LIMIT) -> BDD:
    bdd = BDD(cache_limit=cache_limit)
    for i in range(n):
        assert bdd.add_var() == i
    return bdd


@st.composite
def problems(draw: st.DrawFn, count: int = 1) -> tuple[int, list[tuple]]:
    n = draw(st.integers(1, MAX_VARS))
    return n, [draw(formulas(n)) for _ in range(count)]


weight = st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 3.0))


@st.composite
def weight_tables(draw: st.DrawFn, n: int) -> list[tuple[float, float]]:
    return [(draw(weight), draw(weight)) for _ in range(n)]


def brute_wmc(mask: int, n: int, w: list[tuple[float, float]], extra: int = -1) -> float:
    """Sum of model weights; ``extra >= 0`` keeps only models with x_extra true."""
    total = 0.0
    for a in range(1 << n):
        if (mask >> a) & 1 and (extra < 0 or (a >> extra) & 1):
            total += math.prod(w[i][(a >> i) & 1] for i in range(n))
    return total


def close(x: float, y: float) -> bool:
    return math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-12)


# ------------------------------------------------------------------------ properties


@SETTINGS
@given(problems())
def test_operations_match_truth_tables(problem: tuple[int, list[tuple]]) -> None:
    n, (ast,) = problem
    bdd = manager(n)
    u = build(bdd, ast)
    assert bdd_table(bdd, u, n) == table(ast, n)


@SETTINGS
@given(problems(count=3), st.sampled_from(["and", "or", "xor", "equiv", "implies", "ite"]))
def test_each_binary_operation(problem: tuple[int, list[tuple]], op: str) -> None:
    n, asts = problem
    bdd = manager(n)
    f, g, h = (build(bdd, a) for a in asts)
    tf, tg, th = (table(a, n) for a in asts)
    full = full_mask(n)
    expected = {
        "and": tf & tg,
        "or": tf | tg,
        "xor": tf ^ tg,
        "equiv": full ^ (tf ^ tg),
        "implies": (full ^ tf) | tg,
        "ite": (tf & tg) | ((full ^ tf) & th),
    }[op]
    result = bdd.apply(op, f, g, h) if op == "ite" else bdd.apply(op, f, g)
    assert bdd_table(bdd, result, n) == expected
    assert bdd_table(bdd, bdd.negate(result), n) == full ^ expected


@SETTINGS
@given(problems(count=2), st.integers(1, 6))
def test_canonicity(problem: tuple[int, list[tuple]], cache_limit: int) -> None:
    n, (a, b) = problem
    bdd = manager(n, cache_limit=cache_limit)
    u, v = build(bdd, a), build(bdd, b)
    ta, tb = table(a, n), table(b, n)
    assert u == from_table(bdd, ta, n)
    assert (u == v) == (ta == tb)
    assert (u == bdd.true) == (ta == full_mask(n))
    assert (u == bdd.false) == (ta == 0)
    assert bdd.apply_or(u, bdd.negate(u)) == bdd.true
    assert bdd.apply_and(u, bdd.negate(u)) == bdd.false
    # De Morgan and Shannon expansion through ite are rebuilt to the same id.
    assert bdd.apply_or(u, v) == bdd.negate(bdd.apply_and(bdd.negate(u), bdd.negate(v)))
    x = bdd.var(0)
    shannon = bdd.ite(x, bdd.restrict(u, {0: True}), bdd.restrict(u, {0: False}))
    assert shannon == u


@SETTINGS
@given(problems(), st.data())
def test_restrict_support_sat_count(problem: tuple[int, list[tuple]], data: st.DataObject) -> None:
    n, (ast,) = problem
    bdd = manager(n)
    u = build(bdd, ast)
    mask = table(ast, n)
    values = data.draw(st.dictionaries(st.integers(0, n - 1), st.booleans()))
    r = bdd.restrict(u, values)
    for a in range(1 << n):
        fixed = a
        for i, b in values.items():
            fixed = fixed | (1 << i) if b else fixed & ~(1 << i)
        point = [bool((a >> i) & 1) for i in range(n)]
        assert bdd.evaluate(r, point) == bool((mask >> fixed) & 1)
    assert not bdd.support(r) & set(values)
    depends = {
        i
        for i in range(n)
        for a in range(1 << n)
        if ((mask >> a) & 1) != ((mask >> (a ^ (1 << i))) & 1)
    }
    assert bdd.support(u) == depends
    assert bdd.sat_count(u) == bin(mask).count("1")
    assert bdd.sat_count(u, n + 2) == 4 * bin(mask).count("1")


@SETTINGS
@given(problems(count=2), st.data())
def test_compose_substitutes_a_function_for_a_variable(
    problem: tuple[int, list[tuple]], data: st.DataObject
) -> None:
    n, (f_ast, g_ast) = problem
    level = data.draw(st.integers(0, n - 1))
    bdd = manager(n)
    f, g = build(bdd, f_ast), build(bdd, g_ast)  # g may depend on the variable too
    r = bdd.compose(f, level, g)
    f_mask, g_mask = table(f_ast, n), table(g_ast, n)
    expected = 0
    for a in range(1 << n):
        substituted = a | (1 << level) if (g_mask >> a) & 1 else a & ~(1 << level)
        expected |= ((f_mask >> substituted) & 1) << a
    assert bdd_table(bdd, r, n) == expected
    assert r == from_table(bdd, expected, n)  # canonical: the same node


@given(problems(count=3), st.data())
def test_wmc_and_wmc_many_match_brute_force(
    problem: tuple[int, list[tuple]], data: st.DataObject
) -> None:
    n, asts = problem
    bdd = manager(n)
    w = data.draw(weight_tables(n))
    roots = [build(bdd, a) for a in asts]
    roots += [bdd.negate(roots[0]), bdd.true, bdd.false]
    masks = [table(a, n) for a in asts]
    masks += [full_mask(n) ^ masks[0], full_mask(n), 0]
    expected = [brute_wmc(m, n, w) for m in masks]
    assert all(close(x, y) for x, y in zip(bdd.wmc_many(roots, w), expected, strict=True))
    assert close(bdd.wmc(roots[0], np.array(w)), expected[0])


@SETTINGS
@given(problems(count=3))
def test_collect_keeps_functions_and_canonicity(problem: tuple[int, list[tuple]]) -> None:
    n, asts = problem
    bdd = manager(n)
    roots = [build(bdd, a) for a in asts[:2]]
    build(bdd, asts[2])  # garbage
    kept = bdd.collect(roots)
    assert bdd.stats()["nodes"] == bdd.node_count(kept + [bdd.var(i) for i in range(n)])
    assert bdd.stats()["cache_size"] == 0
    for u, a in zip(kept, asts[:2], strict=True):
        assert bdd_table(bdd, u, n) == table(a, n)
        assert build(bdd, a) == u  # rebuilt after collection: the same ids
    assert bdd_table(bdd, build(bdd, asts[2]), n) == table(asts[2], n)


@SETTINGS
@given(st.lists(st.one_of(st.just(0.0), st.floats(0.0, 4.0)), min_size=1, max_size=20), st.data())
def test_gap_products(factors: list[float], data: st.DataObject) -> None:
    n = len(factors)
    gaps = GapProducts(factors)
    a = data.draw(st.integers(0, n))
    b = data.draw(st.integers(a, n))
    assert close(gaps.product(a, b), math.prod(factors[a:b]))


# ------------------------------------------------------------------------ unit tests


def test_constants_and_variables() -> None:
    bdd = BDD()
    assert (bdd.false, bdd.true) == (0, 1)
    x = bdd.var(bdd.add_var("x"))
    assert bdd.succ(x) == (0, bdd.false, bdd.true)
    assert bdd.level(bdd.true) == bdd.num_vars == 1
    assert (bdd.low(x), bdd.high(x)) == (bdd.false, bdd.true)
    assert (bdd.low(bdd.negate(x)), bdd.high(bdd.negate(x))) == (bdd.true, bdd.false)
    assert bdd.var_name(0) == "x"
    with pytest.raises(ValueError):
        bdd.apply("nope", x, x)
    assert bdd.apply("nand", x, x) == bdd.negate(x)
    assert bdd.apply("nor", x, bdd.false) == bdd.negate(x)


def test_vars_declared_after_nodes_go_below() -> None:
    bdd = BDD()
    a = bdd.var(bdd.add_var())
    f = bdd.apply_or(a, bdd.var(bdd.add_var()))
    c = bdd.var(bdd.add_var())
    g = bdd.apply_and(f, c)
    assert bdd.sat_count(g) == 3
    assert bdd.level(c) == 2 and bdd.level(bdd.true) == 3
    assert bdd.wmc(g, [(1.0, 1.0)] * 3) == 3.0


def test_node_count_shares_nodes() -> None:
    bdd = manager(3)
    x, y, z = (bdd.var(i) for i in range(3))
    yz = bdd.apply_and(y, z)
    f = bdd.apply_or(x, yz)
    assert bdd.node_count([bdd.true]) == 1
    assert bdd.node_count([yz]) == 3  # y, z, terminal
    assert bdd.node_count([f]) == 4
    assert bdd.node_count([f, yz, bdd.negate(f), bdd.negate(yz)]) == 4
    assert bdd.node_count([]) == 0


def test_to_dot() -> None:
    bdd = BDD()
    a, b = bdd.var(bdd.add_var("a")), bdd.var(bdd.add_var('say "b"'))
    f = bdd.apply_xor(a, b)
    dot = bdd.to_dot([f, bdd.negate(a)])
    assert dot.startswith("digraph bdd {") and dot.endswith("}")
    assert 'label="a"' in dot and 'label="say \\"b\\""' in dot
    assert "arrowhead=odot" in dot and "style=dashed" in dot
    assert dot.count("shape=circle") == bdd.node_count([f, bdd.negate(a)]) - 1
    named = bdd.to_dot({"query": f}, names=["A", "B"])
    assert 'label="query"' in named and 'label="A"' in named and 'label="a"' not in named


def test_stats_and_cache_clearing() -> None:
    bdd = manager(6)
    xs = [bdd.var(i) for i in range(6)]
    f = bdd.disjoin([bdd.apply_and(xs[i], xs[i + 3]) for i in range(3)])
    stats = bdd.stats()
    assert stats["nodes"] >= bdd.node_count([f])
    assert stats["cache_size"] > 0 and stats["cache_misses"] > 0
    g = bdd.disjoin([bdd.apply_and(xs[i], xs[i + 3]) for i in range(3)])
    assert g == f and bdd.stats()["cache_hits"] >= stats["cache_hits"]
    bdd.clear_cache()
    assert bdd.stats()["cache_size"] == 0
    assert bdd.disjoin([bdd.apply_and(xs[i], xs[i + 3]) for i in range(3)]) == f


def test_weights_must_cover_all_variables() -> None:
    bdd = manager(3)
    with pytest.raises(ValueError):
        bdd.wmc(bdd.var(0), [(1.0, 1.0)] * 2)
    with pytest.raises(ValueError):
        bdd.sat_count(bdd.var(2), 2)


def test_unsupported_variables_contribute_their_sum() -> None:
    bdd = manager(4)
    f = bdd.var(1)
    w = [(1.0, 0.5), (0.0, 0.25), (2.0, 3.0), (0.0, 0.0)]
    assert bdd.wmc(f, w) == 0.0  # x3 has w_false + w_true == 0
    w[3] = (1.0, 1.0)
    assert math.isclose(bdd.wmc(f, w), 1.5 * 0.25 * 5.0 * 2.0)
    assert math.isclose(bdd.wmc(bdd.true, w), 1.5 * 0.25 * 5.0 * 2.0)


def test_complement_is_not_computed_by_subtraction() -> None:
    bdd = manager(2)
    f = bdd.apply_or(bdd.var(0), bdd.var(1))
    w = [(1e-20, 1.0), (1e-20, 1.0)]
    assert math.isclose(bdd.wmc(bdd.negate(f), w), 1e-40)


# --------------------------------------------------------------- many variables


BIG = 5000


@pytest.fixture(scope="module")
def big() -> tuple[BDD, list[int]]:
    bdd = manager(BIG)
    return bdd, [bdd.var(i) for i in range(BIG)]


def test_big_conjunction_and_disjunction(big: tuple[BDD, list[int]]) -> None:
    bdd, xs = big
    conj = bdd.conjoin(xs)
    assert bdd.node_count([conj]) == BIG + 1
    folded = bdd.true
    for x in reversed(xs):  # bottom-up fold: every step is O(1)
        folded = bdd.apply_and(x, folded)
    assert folded == conj
    disj = bdd.disjoin(xs)
    assert disj == bdd.negate(bdd.conjoin([bdd.negate(x) for x in xs]))
    assert bdd.apply_and(conj, disj) == conj  # a deep apply on two 5000-level BDDs
    assert bdd.support(disj) == set(range(BIG))
    assert bdd.evaluate(disj, [i == BIG - 1 for i in range(BIG)])
    assert not bdd.evaluate(conj, [i != 7 for i in range(BIG)])
    assert bdd.sat_count(conj) == 1 and bdd.sat_count(disj) == 2**BIG - 1
    w = [(0.5, 0.5)] * BIG
    assert bdd.wmc(conj, w) == 0.5**BIG  # underflows to 0.0, but no RecursionError
    w = [(1.0, 1.0)] * (BIG - 1) + [(1.0, 0.0)]
    assert bdd.wmc(conj, w) == 0.0
    assert math.isclose(bdd.wmc(disj, [(0.9999, 0.0001)] * BIG), 1 - 0.9999**BIG)
    assert bdd.restrict(conj, {0: True}) == bdd.conjoin(xs[1:])
    assert bdd.restrict(disj, {BIG - 1: False}) == bdd.disjoin(xs[:-1])
    assert bdd.to_dot([conj]).count("shape=circle") == BIG


def test_big_chain_formula(big: tuple[BDD, list[int]]) -> None:
    bdd, xs = big
    # x0 == x1 == ... == x4999: two models, 2 nodes per level after sharing.
    chain = bdd.conjoin(bdd.apply_equiv(xs[i], xs[i + 1]) for i in range(BIG - 1))
    assert bdd.sat_count(chain) == 2
    assert bdd.node_count([chain]) == 2 * BIG - 1  # x4999 is shared by both polarities
    assert bdd.restrict(chain, {0: True}) == bdd.conjoin(xs[1:])
    w = [(0.5, 0.5)] * BIG
    w[0] = w[-1] = (0.75, 0.25)
    assert math.isclose(
        bdd.wmc(chain, w), 0.25 * 0.25 * 0.5 ** (BIG - 2) + 0.75 * 0.75 * 0.5 ** (BIG - 2)
    )
    # A "reaches the end" chain with ite: r_i = x_i ? r_{i+1} : x_{i+1}.
    r = bdd.true
    for i in reversed(range(BIG - 1)):
        r = bdd.ite(xs[i], r, xs[i + 1])
    assert bdd.evaluate(r, [True] * BIG)
    assert 0.0 < bdd.wmc(r, [(0.5, 0.5)] * BIG) < 1.0


def test_random_formulas_over_many_variables() -> None:
    """A larger smoke test: random clause set, WMC vs sat_count."""
    rng = random.Random(7)
    n = 30
    bdd = manager(n)
    clauses = [
        bdd.disjoin([bdd.var(v) ^ rng.randrange(2) for v in rng.sample(range(n), 3)])
        for _ in range(50)
    ]
    f = bdd.conjoin(clauses)
    count = bdd.sat_count(f)
    assert count > 0
    assert math.isclose(bdd.wmc(f, [(1.0, 1.0)] * n), count)
    for i in itertools.islice(range(n), 5):
        with_i = bdd.wmc(bdd.apply_and(f, bdd.var(i)), [(1.0, 1.0)] * n)
        assert math.isclose(with_i, bdd.sat_count(bdd.apply_and(f, bdd.var(i))))


def test_node_limit_stops_a_growing_compilation():
    from doorlog.kc.bdd import NodeLimitExceeded

    bdd = BDD()
    xs = [bdd.var(bdd.add_var()) for _ in range(12)]
    f = bdd.disjoin([bdd.apply_and(x, y) for x, y in zip(xs[::2], xs[1::2], strict=True)])
    bdd.node_limit = bdd.stats()["nodes"] + 1  # restrict makes nodes too
    with pytest.raises(NodeLimitExceeded):
        bdd.restrict(f, {11: True})

    bdd = BDD(node_limit=10)
    xs = [bdd.var(bdd.add_var()) for _ in range(20)]
    with pytest.raises(NodeLimitExceeded):
        for x, y in zip(xs[::2], xs[1::2], strict=True):
            bdd.apply_or(bdd.apply_and(x, y), bdd.negate(x))
            bdd.conjoin(xs)


def pairs_or(bdd: BDD, n: int) -> int:
    """``x0 x1 | x2 x3 | ...``: pairs of adjacent variables, or-ed in one balanced tree."""
    xs = [bdd.var(bdd.add_var()) for _ in range(n)]
    return bdd.disjoin([bdd.apply_and(x, y) for x, y in zip(xs[::2], xs[1::2], strict=True)])


def test_on_limit_lets_a_stopped_operation_go_on_with_nothing_rebuilt():
    free = BDD()
    f = pairs_or(free, 40)
    reached: list[int] = []

    def raise_by_ten(limit: int) -> int:
        reached.append(limit)
        return limit + 10

    paused = BDD(node_limit=30, on_limit=raise_by_ten)
    g = pairs_or(paused, 40)
    assert len(reached) > 1 and reached == sorted(reached)   # raised again and again
    assert paused.sat_count(g, 40) == free.sat_count(f, 40)
    assert paused.stats()["nodes"] == free.stats()["nodes"]   # every rerun reused its nodes
    assert paused.node_limit == reached[-1] + 10


def test_on_limit_stops_by_raising_or_by_not_raising_the_limit():
    from doorlog.kc.bdd import NodeLimitExceeded

    class Stop(Exception):
        pass

    def stop(limit: int) -> int:
        raise Stop(limit)

    with pytest.raises(Stop):
        pairs_or(BDD(node_limit=30, on_limit=stop), 40)
    with pytest.raises(NodeLimitExceeded):
        pairs_or(BDD(node_limit=30, on_limit=lambda limit: limit), 40)
    assert pairs_or(BDD(node_limit=30, on_limit=lambda limit: None), 40) > 1   # no limit


def test_the_node_limit_counts_the_computed_table_of_one_big_operation():
    """Nodes alone would let one operation solve millions of subproblems into few nodes."""
    from doorlog.kc.bdd import NodeLimitExceeded

    def disjoint_parities(bdd: BDD) -> tuple[int, int]:
        """``parity & x15`` and ``parity & -x15``: AND finds them disjoint only at x15."""
        xs = [bdd.var(bdd.add_var()) for _ in range(16)]
        parity = functools.reduce(bdd.apply_xor, xs[:15])
        return bdd.apply_and(parity, xs[15]), bdd.apply_and(parity, bdd.negate(xs[15]))

    free = BDD()
    f, g = disjoint_parities(free)
    made, solved = free.stats()["nodes"], free.stats()["cache_misses"]
    assert free.apply_and(f, g) == free.false
    assert free.stats()["nodes"] == made and free.stats()["cache_misses"] > solved + 20
    tight = BDD()
    f, g = disjoint_parities(tight)
    tight.clear_cache()
    tight.node_limit = made + 20   # room for every node, not for the subproblems
    with pytest.raises(NodeLimitExceeded):
        tight.apply_and(f, g)
