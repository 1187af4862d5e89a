"""Deterministic predicates answered by SLD resolution, and where it hands over to tables."""

from __future__ import annotations

import pytest

from doorlog import GroundingLimitError, GroundingLimits, Program
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.sld import Fallback, Solver
from doorlog.grounding.unify import substitute, unify
from doorlog.loader import load_text
from doorlog.parser import parse_term
from doorlog.terms import variables

LISTS = ":- use_module(library(lists)).\n"


def solutions(text: str, goal: str, limits: GroundingLimits | None = None) -> list[str]:
    db = ClauseDB()
    load_text(db, LISTS + text, None, None)
    return [str(s) for s in Solver(db, limits or GroundingLimits()).solutions(parse_term(goal))]


def test_one_solution_per_proof_in_prolog_order() -> None:
    text = "p(1). p(2). p(1). q(X, Y) :- p(X), p(Y), X < Y."
    assert solutions(text, "p(X)") == ["p(1)", "p(2)", "p(1)"]
    assert solutions(text, "q(X, Y)") == ["q(1,2)", "q(1,2)"]


@pytest.mark.parametrize("goal, expected", [
    ("(member(X, [1, 2, 3]), X > 1 -> Y = X ; Y = none)", ["2"]),
    ("(member(X, [1, 2, 3]), X > 5 -> Y = X ; Y = none)", ["none"]),
    ("(\\+ member(4, [1, 2, 3]), Y = absent)", ["absent"]),
    ("(member(X, [1, 2]) ; X = 9), Y = X", ["1", "2", "9"]),
    ("findall(A-B, (member(A, [1, 2]), member(B, [a, b])), Y)",
     ["[1-a, 1-b, 2-a, 2-b]"]),
    ("forall(member(X, [2, 4]), 0 =:= X mod 2), Y = even", ["even"]),
    ("call(append, [1], [2], Y)", ["[1, 2]"]),
])
def test_control(goal: str, expected: list[str]) -> None:
    """The value of Y in each solution."""
    db = ClauseDB()
    load_text(db, LISTS, None, None)
    term = parse_term(goal)
    (y,) = [v for v in variables(term) if v.name == "Y"]
    found = []
    for instance in Solver(db, GroundingLimits()).solutions(term):
        bindings: dict = {}
        assert unify(term, instance, bindings)
        found.append(str(substitute(y, bindings)))
    assert found == expected


def test_repeated_calls_are_remembered() -> None:
    """Naive Fibonacci: exponential in SLD resolution, linear with memory of calls."""
    text = ("fib(0, 0). fib(1, 1). fib(N, F) :- N > 1, A is N - 1, B is N - 2, "
            "fib(A, FA), fib(B, FB), F is FA + FB.")
    assert solutions(text, "fib(200, F)") == [
        "fib(200,280571172992510140037611932413038677189525)"]


def test_a_recursion_into_a_variant_falls_back() -> None:
    with pytest.raises(Fallback):
        solutions("e(a, b). e(b, a). p(X, Y) :- e(X, Z), p(Z, Y). p(X, Y) :- e(X, Y).",
                  "p(a, Y)")
    with pytest.raises(Fallback):
        solutions("nat(0). nat(s(X)) :- nat(X).", "nat(X)")


def test_the_engine_tables_what_sld_gives_up() -> None:
    text = ("e(a, b). e(b, a). e(b, c). p(X, Y) :- e(X, Z), p(Z, Y). p(X, Y) :- e(X, Y). "
            "query(p(a, _)).")
    assert Program.from_string(text).query() == {"p(a,a)": 1.0, "p(a,b)": 1.0, "p(a,c)": 1.0}


def test_deep_deterministic_recursions_are_linear() -> None:
    """member/2 over a long list: one table per suffix would keep n^2/2 answers."""
    items = ", ".join(map(str, range(20_000)))
    text = f"{LISTS}l([{items}]). q(X) :- l(L), member(X, L), X > 19998. query(q(_))."
    assert Program.from_string(text).query() == {"q(19999)": 1.0}


def test_an_endless_open_query_stops_at_the_limits() -> None:
    program = Program.from_string("nat(0). nat(s(X)) :- nat(X). query(nat(_)).")
    with pytest.raises(GroundingLimitError, match="nat/1"):
        program.query()
