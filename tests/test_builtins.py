"""Tests of the deterministic builtins, arithmetic and the standard order of terms.

Builtins are called directly, as the engine calls them: ``f(args, goal)``.
Terms are built with a few tiny helpers instead of the parser.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from doorlog.errors import (
    ArithmeticError,
    CallModeError,
    InvalidArgumentType,
    Location,
)
from doorlog.grounding.arithmetic import evaluate
from doorlog.grounding.builtins import BUILTINS
from doorlog.grounding.standard_order import compare_terms, sort_terms, term_key
from doorlog.grounding.unify import substitute
from doorlog.terms import NIL, Number, String, Term, Var, list_items, make_list

LOC = Location(3, 7)


# --- helpers -------------------------------------------------------------------------


def term(x):
    """Python data to a term: ints/floats -> numbers, str -> atom, tuple -> compound,
    list -> Prolog list, Var/Term/String pass through."""
    if isinstance(x, bool):
        raise TypeError(x)
    if isinstance(x, int | float):
        return Number(x)
    if isinstance(x, str):
        return Term(x)
    if isinstance(x, tuple):
        return Term(x[0], tuple(term(a) for a in x[1:]))
    if isinstance(x, list):
        return make_list([term(a) for a in x])
    return x


def L(*items, tail=NIL):  # noqa: N802 - reads like the Prolog list it builds
    return make_list([term(i) for i in items], tail)


def call(name, *args):
    """All solutions of the builtin goal, as a list of binding dicts."""
    goal = Term(name, tuple(term(a) for a in args), location=LOC)
    return list(BUILTINS[(name, len(args))](goal.args, goal))


def values(name, *args, of):
    """For each solution, the values of the variables ``of`` (a tuple of Vars)."""
    return [tuple(substitute(v, b) for v in of) for b in call(name, *args)]


def succeeds(name, *args):
    return len(call(name, *args)) > 0


def ev(x):
    return evaluate(term(x), LOC)


X, Y, Z, W = Var("X"), Var("Y"), Var("Z"), Var("W")


# --- arithmetic ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "expr, expected",
    [
        (("+", 2, 3), 5),
        (("-", 2, 5), -3),
        (("*", 4, 2.5), 10.0),
        (("/", 9, 3), 3.0),
        (("/", 7, 2), 3.5),
        (("//", -7, 2), -4),
        (("//", 7, 2), 3),
        (("mod", -7, 3), 2),
        (("mod", 7, -3), -2),
        (("rem", -7, 3), 2),  # ProbLog: rem is Python's %, like mod
        (("div", -7, 2), -4),
        (("min", 2.5, 1), 1),
        (("max", 2, 3.0), 3.0),
        (("abs", -0.75), 0.75),
        (("abs", -3), 3),
        (("sign", -2.5), -1),
        (("sign", 0), 0),
        (("**", 2, 3), 8),
        (("**", 2.0, 3), 8.0),
        (("^", 2, 3), 8),
        (("^", 2, -1), 0.5),
        (("exp", 2, 3), 8.0),
        (("sqrt", 16), 4.0),
        (("exp", 0), 1.0),
        (("log", 1), 0.0),
        (("log", 2, 8), 3.0),
        (("sin", 0), 0.0),
        (("cos", 0), 1.0),
        (("tan", 0), 0.0),
        (("asin", 0), 0.0),
        (("acos", 1), 0.0),
        (("atan", 0), 0.0),
        (("atan", 1, 1), math.pi / 4),
        (("atan2", 0, 1), 0.0),
        (("float", 3), 3.0),
        (("integer", 2.7), 2),  # ProbLog truncates
        (("float_integer_part", 3.7), 3),
        (("float_fractional_part", 3.75), 0.75),
        (("truncate", -2.7), -2),
        (("round", 2.5), 2),  # Python's round: half to even, as in ProbLog
        (("round", 3.5), 4),
        (("ceiling", 2.1), 3),
        (("floor", -2.1), -3),
        ((">>", 16, 2), 4),
        (("<<", 1, 4), 16),
        (("/\\", 12, 10), 8),
        (("\\/", 12, 10), 14),
        (("xor", 12, 10), 6),
        (("\\", 5), -6),
        (("msb", 1000), 9),
        (("-", 4), -4),
        (("+", 4), 4),
        ("pi", math.pi),
        ("e", math.e),
        ("inf", math.inf),
        (("+", ("*", 2, 3), ("-", 10, ("//", 7, 2))), 13),
    ],
)
def test_evaluate(expr, expected):
    result = ev(expr)
    assert result == expected
    assert type(result) is type(expected)


def test_division_always_gives_float():
    assert type(ev(("/", 9, 3))) is float
    assert math.isnan(ev("nan"))


@pytest.mark.parametrize(
    "expr, fragment",
    [
        (("/", 1, 0), "Division by zero"),
        (("//", 1, 0), "Division by zero"),
        (("mod", 1, 0), "Division by zero"),
        (("/", 1, 0.0), "Division by zero"),
        ("foo", "'foo'/0"),
        (("f", 1), "'f'/1"),
        (("sqrt", -1), "sqrt/1"),
        ((">>", 1.5, 1), ">>/2"),
        (("**", -8, 0.5), "**/2"),
        (("**", 10, 10**9), "**/2"),
        (("exp", 1000), "exp/1"),
        (("+", String("a"), 1), "Not a number"),
    ],
)
def test_evaluate_errors(expr, fragment):
    with pytest.raises(ArithmeticError) as info:
        ev(expr)
    assert fragment in str(info.value)
    assert info.value.location == LOC


def test_unbound_variable_in_expression():
    with pytest.raises(CallModeError) as info:
        ev(("+", Y, 1))
    assert "Y+1" in str(info.value)


def test_is():
    assert values("is", X, ("+", 1, 2), of=(X,)) == [(Number(3),)]
    assert values("is", X, ("+", 0.1, 0.2), of=(X,)) == [(Number(0.3),)]  # ProbLog rounds
    assert succeeds("is", 3, ("+", 1, 2))
    assert not succeeds("is", 3.0, ("+", 1, 2))
    assert not succeeds("is", "foo", 3)


def test_is_errors_name_the_goal():
    with pytest.raises(CallModeError) as info:
        call("is", Z, ("+", Y, 1))
    assert "'is/2'" in str(info.value) and "Z, Y+1" in str(info.value)
    assert info.value.location == LOC
    with pytest.raises(ArithmeticError) as info:
        call("is", X, ("/", 1, 0))
    assert "X is 1/0" in str(info.value) and str(info.value).endswith("at 3:7.")


def test_numeric_comparisons():
    assert succeeds("=:=", 1, 1.0)
    assert not succeeds("=\\=", 1, 1.0)
    assert succeeds("<", 1, ("+", 1, 0.5))
    assert succeeds(">", 2, 1)
    assert succeeds("=<", 2, 2.0)
    assert succeeds(">=", 2, 2)
    assert not succeeds("=<", 3, 2)
    with pytest.raises(CallModeError):
        call("<", X, 2)
    with pytest.raises(ArithmeticError):
        call("=:=", 1, "a")


def test_deep_expression():
    expr = Number(1)
    for _ in range(20_000):
        expr = Term("+", (expr, Number(1)))
    assert evaluate(expr) == 20_001


# --- unification and identity ----------------------------------------------------------


def test_unify_and_identity():
    assert values("=", ("f", X, "b"), ("f", "a", Y), of=(X, Y)) == [(Term("a"), Term("b"))]
    assert not succeeds("=", ("f", X), ("g", X))
    assert succeeds("\\=", "a", "b")
    assert not succeeds("\\=", X, "b")
    assert succeeds("\\==", 1, 1.0)
    assert not succeeds("==", 1, 1.0)
    assert succeeds("==", ("f", X), ("f", X))
    assert not succeeds("==", X, Y)


def test_quoted_atoms():
    quoted = Term("plain", quoted=True)
    assert succeeds("=", quoted, "plain")
    assert not succeeds("\\=", quoted, "plain")
    assert not succeeds("==", quoted, "plain")
    assert succeeds("\\==", quoted, "plain")
    assert compare_terms(quoted, Term("plain")) != 0


# --- standard order ---------------------------------------------------------------------


def test_standard_order_on_mixed_list():
    items = [("g", "a", "b"), "b", String("s"), 2, ("f", "a"), Term("a b"), 1, 1.0, X,
             "a", -3, Term("B"), NIL]
    expected = [X, -3, 1.0, 1, 2, String("s"), Term("B"), Term("a b"), NIL, "a", "b",
                ("f", "a"), ("g", "a", "b")]
    assert values("msort", L(*items), Y, of=(Y,)) == [(L(*expected),)]


def test_order_details():
    assert compare_terms(Number(1.0), Number(1)) == -1  # float first on equal value
    assert compare_terms(Number(1), Number(1.5)) == -1
    assert compare_terms(String("z"), Term("a")) == -1  # ProbLog: strings before atoms
    assert compare_terms(Term("z"), Term("f", (Term("a"),))) == -1
    assert compare_terms(term(("g", "a")), term(("f", "a", "a"))) == -1  # arity first
    assert compare_terms(term(("f", "a", "b")), term(("f", "a", "c"))) == -1
    assert compare_terms(Term("b", quoted=True), Term("b")) == -1  # as ProbLog writes them
    assert succeeds("@<", 1.0, 1)
    assert succeeds("@>", "b", "a")
    assert succeeds("@=<", "a", "a")
    assert succeeds("@>=", ("f", "a"), "z")


def test_compare():
    assert values("compare", X, 1, 2, of=(X,)) == [(Term("<"),)]
    assert values("compare", X, 1, 1.0, of=(X,)) == [(Term(">"),)]
    assert values("compare", X, "a", "a", of=(X,)) == [(Term("="),)]
    assert succeeds("compare", "<", 1, 2)
    assert not succeeds("compare", ">", 1, 2)
    with pytest.raises(InvalidArgumentType):
        call("compare", "foo", 1, 2)


def test_deep_terms_compare_without_recursion():
    a = make_list([Number(i) for i in range(20_000)])
    b = make_list([Number(i) for i in range(19_999)] + [Number(-1)])
    assert compare_terms(a, b) == 1
    assert compare_terms(a, make_list([Number(i) for i in range(20_000)])) == 0
    assert term_key(b) < term_key(a)


def test_sort_family():
    unsorted = L("c", "a", "b", "a", 1, 1.0)
    assert values("sort", unsorted, X, of=(X,)) == [(L(1.0, 1, "a", "b", "c"),)]
    assert values("sort", L(Y, Z, Y), X, of=(X,))[0][0] in (L(Y, Z), L(Z, Y))
    assert values("msort", L("b", "a", "b"), X, of=(X,)) == [(L("a", "b", "b"),)]
    assert succeeds("sort", L("c", "a", "b"), L("a", "b", "c"))
    assert not succeeds("sort", L("c", "a"), L("c", "a"))
    pairs = L(("-", 2, "a"), ("-", 1, "b"), ("-", 2, "c"))
    assert values("keysort", pairs, X, of=(X,)) == [
        (L(("-", 1, "b"), ("-", 2, "a"), ("-", 2, "c")),)
    ]
    assert values("sort", 0, "@>=", L(1, 3, 2, 3), X, of=(X,)) == [(L(3, 3, 2, 1),)]
    assert values("sort", 0, "@>", L(1, 3, 2, 3), X, of=(X,)) == [(L(3, 2, 1),)]
    by_second = L(("p", "a", 2), ("p", "b", 1), ("p", "c", 2))
    assert values("sort", 2, "@=<", by_second, X, of=(X,)) == [
        (L(("p", "b", 1), ("p", "a", 2), ("p", "c", 2)),)
    ]
    assert values("sort", 2, "@<", by_second, X, of=(X,)) == [
        (L(("p", "b", 1), ("p", "a", 2)),)
    ]


def test_sort_errors():
    with pytest.raises(CallModeError) as info:
        call("sort", L("b", tail=Y), X)
    assert info.value.location == LOC
    with pytest.raises(InvalidArgumentType):
        call("sort", "foo", X)
    with pytest.raises(InvalidArgumentType):
        call("keysort", L("a"), X)
    with pytest.raises(CallModeError):
        call("keysort", L(Y), X)
    with pytest.raises(InvalidArgumentType):
        call("sort", 0, "foo", L(1), X)


# --- type tests -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, yes, no",
    [
        ("var", [X], ["a", 1, ("f", X)]),
        ("nonvar", ["a", 1, ("f", X)], [X]),
        ("atom", ["a", NIL], [1, String("a"), ("f", "a"), X]),
        ("number", [1, 2.5], ["a", X]),
        ("integer", [1], [1.0, "a"]),
        ("float", [1.0], [1, "a"]),
        ("atomic", ["a", 1, 2.5], [String("s"), ("f", "a"), X]),  # ProbLog: not strings
        ("compound", [("f", "a"), L(1)], ["a", 1, X]),
        ("callable", ["a", ("f", "a")], [1, String("s"), X]),
        ("is_list", [NIL, L(1, 2), L(1, tail=X)], [X, L(1, tail=Term("b")), "a"]),
        ("ground", ["a", ("f", "a")], [X, ("f", X)]),
        ("simple", [X, "a", String("s")], [("f", "a")]),
        ("primitive", ["a", String("s"), 1], [X, ("f", "a")]),
        ("rational", [], [1, "a"]),
    ],
)
def test_type_tests(name, yes, no):
    assert all(succeeds(name, t) for t in yes)
    assert not any(succeeds(name, t) for t in no)


# --- term construction ------------------------------------------------------------------


def test_univ_both_ways():
    assert values("=..", ("f", "a", Y), X, of=(X,)) == [(L("f", "a", Y),)]
    assert values("=..", "a", X, of=(X,)) == [(L("a"),)]
    assert values("=..", 5, X, of=(X,)) == [(L(5),)]
    assert values("=..", X, L("g", 1, 2), of=(X,)) == [(term(("g", 1, 2)),)]
    assert values("=..", X, L(5), of=(X,)) == [(Number(5),)]
    assert values("=..", ("f", "a"), L(X, tail=Y), of=(X, Y)) == [(Term("f"), L("a"))]
    quoted = Term("q", (Number(1),), quoted=True)
    [(parts,)] = values("=..", quoted, X, of=(X,))
    assert list_items(parts)[0][0].quoted


@pytest.mark.parametrize(
    "args, error",
    [
        ((X, NIL), CallModeError),
        ((X, L(5, "a")), InvalidArgumentType),
        ((X, L(Y, "a")), CallModeError),
        ((X, Y), CallModeError),
        ((X, L("f", tail=Y)), CallModeError),
        ((("f", "a"), "foo"), InvalidArgumentType),
    ],
)
def test_univ_errors(args, error):
    with pytest.raises(error) as info:
        call("=..", *args)
    assert info.value.location == LOC


def test_functor_both_ways():
    assert values("functor", ("f", "a", "b"), X, Y, of=(X, Y)) == [(Term("f"), Number(2))]
    assert values("functor", "a", X, Y, of=(X, Y)) == [(Term("a"), Number(0))]
    assert values("functor", 5, X, Y, of=(X, Y)) == [(Number(5), Number(0))]
    [(made,)] = values("functor", X, "foo", 3, of=(X,))
    assert made.functor == "foo" and len(made.args) == 3
    assert len({id(a) for a in made.args}) == 3 and all(type(a) is Var for a in made.args)
    assert values("functor", X, "foo", 0, of=(X,)) == [(Term("foo"),)]
    assert values("functor", X, 5, 0, of=(X,)) == [(Number(5),)]
    assert not succeeds("functor", ("f", "a"), "g", Y)


def test_functor_errors():
    with pytest.raises(CallModeError) as info:
        call("functor", X, Y, Z)
    assert info.value.location == LOC and "'functor/3'" in str(info.value)
    with pytest.raises(InvalidArgumentType):
        call("functor", X, ("f", "a"), 1)
    with pytest.raises(InvalidArgumentType):
        call("functor", X, "foo", -1)


def test_arg():
    assert values("arg", 2, ("f", "a", "b"), X, of=(X,)) == [(Term("b"),)]
    assert not succeeds("arg", 3, ("f", "a", "b"), X)
    assert not succeeds("arg", 0, ("f", "a", "b"), X)
    assert not succeeds("arg", 1, "a", X)
    assert values("arg", X, ("f", "a", "b"), Y, of=(X, Y)) == [
        (Number(1), Term("a")),
        (Number(2), Term("b")),
    ]
    assert values("arg", X, ("f", "a", "b", "a"), "a", of=(X,)) == [(Number(1),), (Number(3),)]
    with pytest.raises(CallModeError):
        call("arg", 1, X, Y)
    with pytest.raises(InvalidArgumentType):
        call("arg", "a", ("f", "a"), Y)


def test_copy_term():
    [(copy,)] = values("copy_term", ("f", X, Y, X), Z, of=(Z,))
    a, b, c = copy.args
    assert type(a) is Var and a is c and a is not X and b is not Y and a is not b
    assert values("copy_term", ("f", "a"), Z, of=(Z,)) == [(term(("f", "a")),)]


# --- integers ---------------------------------------------------------------------------


def test_between():
    assert values("between", 1, 3, X, of=(X,)) == [(Number(1),), (Number(2),), (Number(3),)]
    assert call("between", 3, 1, X) == []
    assert succeeds("between", 1, 3, 3)
    assert not succeeds("between", 1, 3, 4)
    with pytest.raises(InvalidArgumentType):
        call("between", 1, "inf", X)  # ProbLog has no infinite between/3
    with pytest.raises(CallModeError):
        call("between", 1, Y, X)
    huge = BUILTINS[("between", 3)]((Number(1), Number(10**12), X), Term("between"))
    assert next(iter(huge)) == {X: Number(1)}  # lazy: no list of 10**12 solutions


def test_succ_and_plus():
    assert values("succ", 3, X, of=(X,)) == [(Number(4),)]
    assert values("succ", X, 4, of=(X,)) == [(Number(3),)]
    assert values("succ", X, 0, of=(X,)) == [(Number(-1),)]  # ProbLog does not check signs
    assert succeeds("succ", 3, 4) and not succeeds("succ", 3, 5)
    assert values("plus", 1, 2, X, of=(X,)) == [(Number(3),)]
    assert values("plus", 1, X, 3, of=(X,)) == [(Number(2),)]
    assert values("plus", X, 2, 3, of=(X,)) == [(Number(1),)]
    assert succeeds("plus", 1, 2, 3) and not succeeds("plus", 1, 2, 4)
    with pytest.raises(CallModeError):
        call("succ", X, Y)
    with pytest.raises(CallModeError):
        call("plus", X, Y, 3)
    with pytest.raises(InvalidArgumentType):
        call("plus", 1, 2.0, X)


# --- lists ---------------------------------------------------------------------------------


def test_length_both_modes():
    assert values("length", L("a", "b"), X, of=(X,)) == [(Number(2),)]
    assert succeeds("length", NIL, 0)
    assert not succeeds("length", L("a"), 2)
    [(made,)] = values("length", X, 3, of=(X,))
    items, tail = list_items(made)
    assert tail == NIL and len(items) == 3 and len({id(i) for i in items}) == 3
    [(rest,)] = values("length", L("a", tail=Y), 3, of=(Y,))
    assert len(list_items(rest)[0]) == 2
    assert call("length", X, -1) == []
    assert call("length", L("a", "b", tail=Y), 1) == []


@pytest.mark.parametrize(
    "args, error",
    [
        ((X, Y), CallModeError),
        ((L("a", tail=X), Y), CallModeError),
        (("foo", Y), InvalidArgumentType),
        ((L("a"), "foo"), InvalidArgumentType),
        ((L("a", tail=Term("b")), Y), InvalidArgumentType),
    ],
)
def test_length_errors(args, error):
    with pytest.raises(error) as info:
        call("length", *args)
    assert info.value.location == LOC
    assert "'length/2'" in str(info.value)


def test_atom_number():
    assert values("atom_number", "12", X, of=(X,)) == [(Number(12),)]
    assert values("atom_number", "2.5", X, of=(X,)) == [(Number(2.5),)]
    assert values("atom_number", "3.0", X, of=(X,)) == [(Number(3),)]
    assert call("atom_number", "abc", X) == []
    assert values("atom_number", X, 2.5, of=(X,)) == [(Term("2.5"),)]
    assert succeeds("atom_number", "3", 3)
    with pytest.raises(CallModeError):
        call("atom_number", X, Y)


# --- property tests ------------------------------------------------------------------------

_VARS = [Var("A"), Var("B"), Var("C")]
_leaves = st.one_of(
    st.sampled_from(_VARS),
    st.integers(-5, 5).map(Number),
    st.floats(-5, 5, allow_nan=False).map(Number),
    st.sampled_from(["", "a", "b"]).map(String),
    st.sampled_from([("a", False), ("b", False), ("a", True), ("a b", False), ("[]", False)])
    .map(lambda p: Term(p[0], quoted=p[1])),
)
terms = st.recursive(
    _leaves,
    lambda children: st.builds(
        lambda name, args: Term(name, tuple(args)),
        st.sampled_from(["f", "g", "."]),
        st.lists(children, min_size=1, max_size=3),
    ),
    max_leaves=12,
)


def _sign(n: int) -> int:
    return (n > 0) - (n < 0)


@settings(max_examples=300, deadline=None)
@given(terms, terms, terms)
def test_compare_is_a_total_order(a, b, c):
    assert compare_terms(a, a) == 0
    assert compare_terms(a, b) == -compare_terms(b, a)
    assert (compare_terms(a, b) == 0) == (a == b)  # consistent with ==/2
    if compare_terms(a, b) <= 0 and compare_terms(b, c) <= 0:
        assert compare_terms(a, c) <= 0
    assert _sign((term_key(a) > term_key(b)) - (term_key(a) < term_key(b))) == compare_terms(a, b)


@settings(max_examples=200, deadline=None)
@given(st.lists(terms, max_size=8))
def test_sort_is_strictly_increasing_set_of_input(items):
    [bindings] = call("sort", make_list(items), X)
    result, tail = list_items(substitute(X, bindings))
    assert tail == NIL
    assert all(compare_terms(p, q) < 0 for p, q in zip(result, result[1:], strict=False))
    assert all(any(r == i for i in items) for r in result)
    assert all(any(r == i for r in result) for i in items)
    assert sort_terms(items, unique=True) == result


_int_exprs = st.recursive(
    st.integers(-20, 20),
    lambda sub: st.tuples(st.sampled_from(["+", "-", "*", "//", "mod", "min", "max"]), sub, sub),
    max_leaves=10,
)

_PYTHON = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
    "//": lambda a, b: a // b,
    "mod": lambda a, b: a % b,
    "min": min,
    "max": max,
}


def _python_value(expr):
    if isinstance(expr, int):
        return expr
    op, a, b = expr
    return _PYTHON[op](_python_value(a), _python_value(b))


@settings(max_examples=300, deadline=None)
@given(_int_exprs)
def test_evaluate_agrees_with_python_on_integers(expr):
    try:
        expected = _python_value(expr)
    except ZeroDivisionError:
        with pytest.raises(ArithmeticError):
            ev(expr)
        return
    result = ev(expr)
    assert result == expected and type(result) is int
