"""Unification, substitution, renaming and variant keys."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from doorlog.grounding.unify import (
    rename,
    renamed_instance,
    substitute,
    unify,
    variant_key,
)
from doorlog.terms import NIL, Number, Term, Var, is_ground, make_list, variables

X, Y, Z = Var("X"), Var("Y"), Var("Z")


def f(*args):
    return Term("f", tuple(args))


def test_unify_binds_both_sides():
    b = {}
    assert unify(f(X, Term("b")), f(Term("a"), Y), b)
    assert substitute(f(X, Y), b) == f(Term("a"), Term("b"))


def test_unify_fails_on_clash_and_keeps_int_and_float_apart():
    assert not unify(f(Term("a")), f(Term("b")), {})
    assert not unify(Number(1), Number(1.0), {})
    assert not unify(f(X), Term("f", (X, Y)), {})


def test_shared_variables_propagate_through_chains():
    b = {}
    assert unify(f(X, Y, Z), f(Y, Z, Number(3)), b)
    assert substitute(X, b) == Number(3)


def test_quoted_atoms_unify_only_leniently():
    quoted, plain = Term("plain", quoted=True), Term("plain")
    assert not unify(quoted, plain, {})
    assert unify(quoted, plain, {}, lenient_quotes=True)


def test_deep_lists_unify_and_substitute_without_recursion():
    items = [Number(i) for i in range(20000)]
    b = {}
    assert unify(make_list(items), make_list(items[:-1], Term(".", (X, NIL))), b)
    assert b[X] == Number(19999)
    assert substitute(make_list([X] * 3), b) == make_list([Number(19999)] * 3)


def test_rename_makes_fresh_variables_consistently():
    mapping = {}
    renamed = rename(f(X, Y, X), mapping)
    assert renamed.args[0] is renamed.args[2] is mapping[X]
    assert renamed.args[0] is not X


def test_variant_key_equal_exactly_for_variants():
    assert variant_key(f(X, Y, X)) == variant_key(f(Y, Z, Y))
    assert variant_key(f(X, Y, X)) != variant_key(f(X, Y, Y))
    assert variant_key(f(X, Term("a"))) != variant_key(f(X, X))


atoms = st.sampled_from(["a", "b", "c"]).map(Term)
numbers = st.integers(-3, 3).map(Number)
var_pool = [Var(n) for n in "ABCD"]
terms = st.recursive(
    st.one_of(atoms, numbers, st.sampled_from(var_pool)),
    lambda children: st.builds(lambda name, args: Term(name, tuple(args)),
                               st.sampled_from(["f", "g"]),
                               st.lists(children, min_size=1, max_size=3)),
    max_leaves=8,
)


@settings(max_examples=300, deadline=None)
@given(terms, terms)
def test_a_unifier_makes_both_terms_equal(a, b):
    bindings = {}
    if unify(a, b, bindings):
        assert substitute(a, bindings) == substitute(b, bindings)


@settings(max_examples=200, deadline=None)
@given(terms)
def test_variables_and_groundness_agree(t):
    assert is_ground(t) == (not variables(t))


@settings(max_examples=300, deadline=None)
@given(terms, terms, terms)
def test_a_renamed_instance_is_the_instance_of_the_renaming(goal, head, other):
    """One pass for a body goal: the mapping holds the clause's variables bound by its
    head (``head``'s variables unified with ``other``), fresh ones made on the way."""
    bindings, mapping = {}, {v: Var(v.name) for v in variables(head)}
    if not unify(rename(head, mapping), other, bindings):
        return
    lazy = dict(mapping)
    result = renamed_instance(goal, lazy, bindings)
    assert lazy.keys() == mapping.keys() | variables(goal)
    assert result == substitute(rename(goal, dict(lazy)), bindings)   # the same fresh ones
    assert all(type(lazy[v]) is Var and lazy[v] is not v for v in variables(goal) - mapping.keys())
    assert renamed_instance(goal, lazy, bindings) == result   # a later goal reuses them


def test_a_deep_renamed_instance_needs_no_recursion():
    items = make_list([X] * 20000, Y)
    mapping = {X: Number(1)}
    result = renamed_instance(items, mapping, {})
    assert result == make_list([Number(1)] * 20000, mapping[Y]) and mapping[Y] is not Y


def test_occurs_check_rejects_infinite_terms():
    assert not unify(X, f(X), {})
    assert not unify(f(X, Y), f(Y, f(X)), {})
