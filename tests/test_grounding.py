"""The grounder: relevant ground programs, tabling, cycles, error positions."""

from __future__ import annotations

import pytest

from doorlog import NegativeCycle, NonGroundProbabilisticClause, UnknownClause
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.engine import Grounder
from doorlog.loader import load_text
from doorlog.parser import parse_term


def grounder(text: str) -> Grounder:
    db = ClauseDB()
    load_text(db, text, None, None)
    return Grounder(db)


def answers(g: Grounder, goal: str) -> list[str]:
    return sorted(str(term) for term, _ in g.solve(parse_term(goal)))


def test_only_the_relevant_part_is_grounded():
    facts = " ".join(f"0.5::f({i})." for i in range(1000))
    g = grounder(facts + " q :- f(7).")
    g.solve(parse_term("q"))
    assert len(g.program.choices) == 1


def test_duplicate_derivations_share_one_node_with_one_body():
    g = grounder("0.3::a. 0.4::b. p :- a, b. p :- a, b.")
    (_, lit), = g.solve(parse_term("p"))
    assert len(g.program.bodies[lit]) == 1


def test_a_final_answer_of_one_literal_is_that_literal():
    g = grounder("0.3::a. p :- a. q :- p.")
    (_, a), = g.solve(parse_term("a"))
    assert [lit for _, lit in g.solve(parse_term("q"))] == [a] and a in g.program.choices


def test_open_calls_of_instantiation_tests_keep_their_own_answers():
    g = grounder("0.5::s. 0.5::t. p(X) :- var(X), s, X = a. p(a) :- t.")
    (_, open_lit), = g.solve(parse_term("p(X)"))
    (_, ground_lit), = g.solve(parse_term("p(a)"))
    assert open_lit != ground_lit and ground_lit in g.program.choices


def test_findall_answers_with_one_literal_stand_or_fall_together():
    g = grounder("d(1). d(2). 0.4::b(3). n(N) :- findall(X-Y, (b(X), d(Y)), L), length(L, N).")
    assert answers(g, "n(_)") == ["n(0)", "n(2)"]


def test_certain_answers_have_the_true_literal():
    g = grounder("e(1,2). e(2,3). r(X,Y) :- e(X,Y). r(X,Y) :- e(X,Z), r(Z,Y).")
    assert [lit for _, lit in g.solve(parse_term("r(1,X)"))] == [0, 0]


def test_left_recursion_terminates_with_all_answers():
    g = grounder("e(1,2). e(2,3). e(3,1). r(X,Y) :- r(X,Z), e(Z,Y). r(X,Y) :- e(X,Y).")
    assert answers(g, "r(1,X)") == ["r(1,1)", "r(1,2)", "r(1,3)"]


def test_open_calls_and_ground_calls_share_answer_nodes():
    g = grounder("0.5::e(1,2). r(X) :- e(1,X).")
    (_, open_node), = g.solve(parse_term("r(X)"))
    (_, ground_node), = g.solve(parse_term("r(2)"))
    assert open_node == ground_node


def test_probabilistic_rule_has_one_choice_per_body_instance():
    # ProbLog: 0.5::h(X) :- b(X, Y) with two Y gives P(h(1)) = 0.75.
    g = grounder("b(1,a). b(1,b). 0.5::h(X) :- b(X, Y).")
    g.solve(parse_term("h(1)"))
    assert len(g.program.choices) == 2


def test_negative_cycle_names_the_atoms_and_the_negation():
    g = grounder("0.5::a.\nb :- a, \\+ c.\nc :- \\+ b.")
    with pytest.raises(NegativeCycle) as info:
        g.solve(parse_term("b"))
    assert "b" in str(info.value) and "c" in str(info.value)
    assert info.value.location.line in (2, 3)


def test_unknown_clause_points_at_the_call():
    g = grounder("0.5::a.\nb :- a, undefined_pred(1).")
    with pytest.raises(UnknownClause) as info:
        g.solve(parse_term("b"))
    assert str(info.value) == "No clauses found for 'undefined_pred/1' at 2:9."


def test_non_ground_probabilistic_fact_called_openly():
    g = grounder("0.5::f(X).")
    with pytest.raises(NonGroundProbabilisticClause):
        g.solve(parse_term("f(_)"))
    assert answers(grounder("0.5::f(X)."), "f(3)") == ["f(3)"]
