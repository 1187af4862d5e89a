"""Flattened circuits: batched log-space counts and marginals equal the BDD's own."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from doorlog import Program
from doorlog.kc.bdd import BDD
from doorlog.kc.bdd_compiler import bdd_to_nnf
from doorlog.kc.flat import FlatCircuit
from doorlog.kc.nnf import AND, LIT_FALSE, OR
from doorlog.lfi import learn


@st.composite
def random_bdd(draw):
    n = draw(st.integers(1, 6))
    bdd = BDD()
    xs = [bdd.var(bdd.add_var()) for _ in range(n)]
    f = draw(st.sampled_from([bdd.true, bdd.false, *xs]))
    for _ in range(draw(st.integers(0, 8))):
        g = draw(st.sampled_from(xs))
        if draw(st.booleans()):
            g = bdd.negate(g)
        op = draw(st.sampled_from([bdd.apply_and, bdd.apply_or, bdd.apply_xor]))
        f = op(f, g)
    return bdd, f, n


weights = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(random_bdd(), st.data())
def test_batched_counts_and_marginals_match_the_bdd(case, data):
    bdd, f, n = case
    nnf, roots = bdd_to_nnf(bdd, {"f": f}, n)
    flat = FlatCircuit.from_nnf(nnf, roots, n)
    rows = data.draw(st.integers(1, 4))
    w1 = np.array(data.draw(st.lists(st.lists(weights, min_size=n, max_size=n),
                                     min_size=rows, max_size=rows)))
    w0 = np.array(data.draw(st.lists(st.lists(weights, min_size=n, max_size=n),
                                     min_size=rows, max_size=rows)))
    counts = flat.wmc_batch(w1, w0)
    log_z, marginals = flat.marginals_batch(w1, w0)
    for r in range(rows):
        pairs = list(zip(w0[r], w1[r], strict=True))
        expected = bdd.wmc(f, pairs)
        assert counts[r] == pytest.approx(expected, abs=1e-12)
        # one row at a time gives the same as the batch
        assert flat.wmc_batch(w1[r:r + 1], w0[r:r + 1])[0] == pytest.approx(counts[r],
                                                                          abs=1e-15)
        if expected > 1e-12:
            with_true = [bdd.wmc(bdd.apply_and(f, bdd.var(i)), pairs) for i in range(n)]
            assert marginals[r] == pytest.approx(np.array(with_true) / expected, abs=1e-9)
        elif log_z[r] == -np.inf:
            assert expected == 0 and np.isnan(marginals[r]).all()


def variables(nnf, root: int) -> set[int]:
    """The variables of the literals below ``root``."""
    return {nnf.vars[n] for n in nnf.below([root]) if nnf.kinds[n] <= LIT_FALSE}


@settings(max_examples=100, deadline=None)
@given(random_bdd())
def test_bdd_to_nnf_is_smooth_decomposable_deterministic(case):
    bdd, f, n = case
    nnf, roots = bdd_to_nnf(bdd, {"f": f}, n)
    root = roots["f"]
    if root == nnf.false:
        return
    assert variables(nnf, root) == set(range(n))  # smooth at the root
    for node in nnf.below([root]):
        kids = nnf.children[node]
        if nnf.kinds[node] == OR and kids:
            scopes = [variables(nnf, k) for k in kids]
            assert all(s == scopes[0] for s in scopes)
        if nnf.kinds[node] == AND and kids:
            scopes = [variables(nnf, k) for k in kids]
            assert sum(map(len, scopes)) == len(set().union(*scopes))
    # determinism: the model count equals the BDD's (no model counted twice)
    flat = FlatCircuit.from_nnf(nnf, roots, n)
    ones = np.ones((1, n))
    assert flat.wmc_batch(ones, ones)[0] == pytest.approx(bdd.sat_count(f, n), rel=1e-12)


def test_counts_far_below_the_smallest_float_stay_exact_in_log_space():
    bdd = BDD()
    xs = [bdd.var(bdd.add_var()) for _ in range(1000)]
    f = bdd.conjoin(xs)
    nnf, roots = bdd_to_nnf(bdd, {"f": f}, 1000)
    flat = FlatCircuit.from_nnf(nnf, roots, 1000)
    w1 = np.full((2, 1000), 0.1)
    log_z = flat.wmc_batch(w1, root="f", log=True)
    assert math.exp(log_z[0]) == 0.0  # 1e-1000: zero in plain floats
    assert log_z == pytest.approx([1000 * math.log(0.1)] * 2, rel=1e-12)
    _, marginals = flat.marginals_batch(w1)
    assert marginals == pytest.approx(np.ones((2, 1000)))


def test_an_example_of_probability_1e_minus_400_is_not_discarded():
    facts = "\n".join(f"t(0.4)::f({i})." for i in range(1000))
    example = {f"f({i})": i % 2 == 0 for i in range(1000)}  # P = 0.4^500 0.6^500 ~ 1e-310
    rare = {f"f({i})": True for i in range(1000)}          # P = 0.4^1000 ~ 1e-398
    result = learn(Program.from_string(facts), [example, rare], max_iter=1)
    expected = 500 * math.log(0.4) + 500 * math.log(0.6) + 1000 * math.log(0.4)
    assert result.log_likelihoods[0] == pytest.approx(expected, rel=1e-12)
    assert result.weights == pytest.approx({f"f({i})": 1.0 if i % 2 == 0 else 0.5
                                            for i in range(1000)})
