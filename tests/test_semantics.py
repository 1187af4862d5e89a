"""ProbLog's semantics where tabling could change it: values worked out by hand.

Each case says which worlds make the query true; the probabilities are the
products of the facts' probabilities in those worlds.
"""

from __future__ import annotations

import pytest

from doorlog import Program

MARK = """
0.1::s. 0.8::t.
mark(X, Y) :- var(X), s, X = u.
mark(X, Y) :- var(Y), t, Y = u.
done(X, Y) :- X == u, Y == u.
done(X, Y) :- mark(X, Y), done(X, Y).
q :- done(_, _).
query(q).
"""

MARK_LIST = """
0.1::s. 0.8::t.
mark([X, Y]) :- var(X), s, X = u.
mark([X, Y]) :- var(Y), t, Y = u.
done([X, Y]) :- X == u, Y == u.
done(L) :- mark(L), done(L).
q :- done([_, _]).
query(q).
"""

CASES = {
    # done(_, _) needs both bindings, one made under s, the other under t:
    # only the world {s, t} proves q (the call done(u, B) has its own answers,
    # not those of the call done(u, u), which holds in every world).
    "both bindings, tested with var/1 and ==/2": (MARK, {"q": 0.1 * 0.8}),
    "the same inside a list": (MARK_LIST, {"q": 0.1 * 0.8}),
    "one probabilistic binding": (
        MARK.replace("0.8::t.", "t."), {"q": 0.1}),
    # An open query: the answer p(unknown, B) of the first clause is not its
    # instance p(unknown, unknown) of the second to fill/2, which tests with ==/2.
    "an open call into a pure predicate from one that tests instantiation": (
        "0.1::p1. 0.8::p2. p(A, B) :- p1, A = unknown. p(A, B) :- p2, B = unknown. "
        "fill(A, B) :- A == unknown, B == unknown. fill(A, B) :- p(A, B), fill(A, B). "
        "query(fill(_, _)).",
        {"fill(unknown,unknown)": 0.1 * 0.8}),
    # The call p(X) finds p(a) through both clauses (s or t); the call p(a)
    # fails var(a), so only t proves it.
    "a ground call and an open call of an instantiation test": (
        "0.3::s. 0.6::t. p(X) :- var(X), s, X = a. p(a) :- t. "
        "open :- p(X), X == a. ground :- p(a). query(open). query(ground).",
        {"open": 1 - 0.7 * 0.4, "ground": 0.6}),
    "nonvar/1 and \\==/2 see the caller's bindings": (
        "0.5::s. p(X, Y) :- nonvar(X), X \\== Y, s. q :- p(a, _). r :- p(_, a). "
        "query(q). query(r).",
        {"q": 0.5, "r": 0.0}),
    # a needs b and its 0.5 rule, and not (c and the 0.5 negative rule);
    # a certain negative rule (d, e) makes the atom false whenever c holds.
    "negative heads": (
        "0.7::b. 0.2::c. 0.5::a :- b. 0.5::\\+a :- c. 0.5::d :- b. \\+d :- c. "
        "0.5::e :- b. 1.0::\\+e :- c. query(a). query(d). query(e).",
        {"a": 0.35 * (1 - 0.2 * 0.5), "d": 0.35 * 0.8, "e": 0.35 * 0.8}),
    "a negative head before the positive clauses": (
        "0.4::c. \\+a :- c. a. query(a).", {"a": 0.6}),
    "only negative heads: the atom is false": (
        "0.4::c. \\+a :- c. query(a).", {"a": 0.0}),
    "a negative head in an annotated disjunction": (
        "0.6::b. 0.3::\\+a; 0.7::c :- b. a. query(a). query(c).",
        {"a": 1 - 0.6 * 0.3, "c": 0.6 * 0.7}),
    "non-ground negative heads": (
        "0.5::q(1). 0.5::q(2). 0.4::r(2). p(X) :- q(X). \\+p(X) :- r(X). query(p(_)).",
        {"p(1)": 0.5, "p(2)": 0.5 * 0.6}),
    # findall/3 keeps one element per proof, in the order Prolog finds them.
    "findall/3 keeps duplicate proofs": (
        "q(a). q(b). q(a). r(X) :- q(X). r(a) :- true. p(L) :- findall(X, r(X), L). "
        "query(p(_)).",
        {"p([a, b, a, a])": 1.0}),
    "findall/3 over a list with repeated elements": (
        ":- use_module(library(lists)). "
        "n(N) :- findall(X, member(X, [x, y, x]), L), length(L, N). query(n(_)).",
        {"n(3)": 1.0}),
    # Proofs s(a); s(b); s(a), s(b); s(b): each world lists the proofs it makes
    # true.  Lists that no world gives (such as [a, a]) are answers of
    # probability 0, as ProbLog prints them.
    "findall/3 over probabilistic proofs": (
        "0.4::s(a). 0.5::s(b). t(X) :- s(X). t(X) :- s(X), s(b). "
        "w(L) :- findall(X, t(X), L). query(w(_)).",
        {"w([])": 0.6 * 0.5, "w([a])": 0.4 * 0.5, "w([b, b])": 0.6 * 0.5,
         "w([a, b, a, b])": 0.4 * 0.5, "w([a, a])": 0.0, "w([a, b, b])": 0.0,
         "w([b, a, b])": 0.0}),
}


@pytest.mark.parametrize("knowledge", ["bdd", "ddnnf"])
@pytest.mark.parametrize("name", list(CASES))
def test_semantics(name: str, knowledge: str) -> None:
    text, expected = CASES[name]
    assert Program.from_string(text).query(knowledge=knowledge) == pytest.approx(
        expected, abs=1e-12)


def test_findall_over_a_recursion_collects_its_answers() -> None:
    """Proofs through a cycle would never end (Prolog loops): there, a call's proofs
    are its answers.  p(a, Y) proves b, then through p(b, Y) the elements a and c,
    then, through the recursive call p(a, Y), its three answers once each."""
    text = ("e(a, b). e(b, a). e(b, c). p(X, Y) :- e(X, Y). p(X, Y) :- e(X, Z), p(Z, Y). "
            "r(L) :- findall(Y, p(a, Y), L). query(r(_)).")
    assert Program.from_string(text).query() == {"r([b, a, c, b, a, c])": 1.0}
