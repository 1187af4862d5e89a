"""Evidence propagation: ``Program.query`` grounds its queries under what the
evidence forces, as ProbLog's marginal task does, and still answers exactly."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from worlds import RandomProgram, random_programs

from doorlog import GroundingLimits, Program

ENDLESS = ":- use_module(library(lists)).\n"
"""``member(X, L)`` over an unbound list has ever longer answers: grounding it never ends."""


@settings(max_examples=300, deadline=None)
@given(random_programs(), st.sampled_from(["bdd", "ddnnf"]))
def test_answers_under_propagated_evidence_are_the_enumerated_ones(
        program: RandomProgram, knowledge: str) -> None:
    if not any(program.consistent(model) for _, model in program.worlds()):
        return
    answers = Program.from_string(program.text()).query(knowledge=knowledge)
    assert answers == pytest.approx(program.conditional(), abs=1e-9)


def test_a_body_fails_at_a_goal_the_evidence_falsifies():
    text = ENDLESS + """0.5::b.
        p :- b, member(X, L), X == 1.
        q :- \\+ b.
        evidence(\\+ b).
        query(p). query(q).
        """
    answers = Program.from_string(text).query(limits=GroundingLimits(max_passes=20))
    assert answers == {"p": 0.0, "q": 1.0}


def test_a_call_whose_answers_are_its_own_meets_the_evidence_too():
    # \= makes d/2 test instantiation, so the open call d(X, Y) answers with a
    # node of its own for d(1, a); its derivation is the body the evidence
    # falsified, so it is no answer (fuzz run S8, shard 1, #46283).
    text = ENDLESS + """0.5::b. 0.4::c.
        d(1, a) :- b, c, L = [x], L \\= [].
        f(X, Y) :- d(X, Y).
        g :- f(X, Y), member(Z, L), Z == 1.
        evidence(\\+ d(1, a)).
        query(g).
        """
    assert Program.from_string(text).query(limits=GroundingLimits(max_passes=20)) == {"g": 0.0}


def test_the_other_tasks_ground_without_it_as_problogs_do():
    # With propagation p's body would stop at b, and c would not be in the MPE.
    text = "0.5::b. 0.4::c. p :- b, c. evidence(\\+ b). query(p)."
    assert Program.from_string(text).mpe().to_text() == "\\+p\n% Probability: 0.3\n"


def test_atoms_defined_before_propagation_keep_their_definitions():
    # smokes(p1) is defined while grounding the evidence (a cycle through
    # smokes(p2)); the open query asthma(_) reaches it again through smokes(X),
    # where smokes(p2) reads as certain.  That simplified body is not smokes(p1)
    # outside the evidence, so it must not join smokes(p1), on which the
    # evidence itself depends.  The figures are ProbLog 2.3's.
    text = """
        person(p1). person(p2). person(p3). person(p4).
        friend(p1, p2). friend(p2, p1). friend(p2, p3). friend(p3, p4). friend(p4, p2).
        0.3::stress(X) :- person(X).
        0.2::influences(X, Y) :- friend(X, Y).
        smokes(X) :- stress(X).
        smokes(X) :- friend(X, Y), influences(Y, X), smokes(Y).
        0.4::asthma(X) :- smokes(X).
        evidence(smokes(p2), true).
        evidence(asthma(p4), false).
        query(smokes(p1)). query(smokes(p3)). query(asthma(_)).
        """
    for knowledge in ("bdd", "ddnnf"):
        assert Program.from_string(text).query(knowledge=knowledge) == pytest.approx({
            "smokes(p1)": 0.5087719298245614, "smokes(p3)": 0.30000000000000004,
            "asthma(p1)": 0.20350877192982456, "asthma(p2)": 0.4000000000000002,
            "asthma(p3)": 0.12000000000000006}, abs=1e-12)


def test_a_program_that_asserts_is_grounded_without_propagation():
    text = """:- use_module(library(assert)).
        0.5::b. 0.5::c.
        e :- b, assertz(extra).
        extra :- c.
        p :- extra.
        evidence(e).
        query(p).
        """
    assert Program.from_string(text).query() == pytest.approx({"p": 1.0})


def test_the_fuzz_program_b23_is_answered_as_problog_answers_it():
    text = (Path(__file__).resolve().parent.parent / "tools" / "fuzz" / "bugs"
            / "B23-s7-22619.pl").read_text(encoding="utf-8")
    answers = Program.from_string(text).query(limits=GroundingLimits(max_passes=60))
    assert answers == {"f7": 0.0, "c4(X1,a)": 0.0}   # ProbLog 2.3: the same, in 0.2 s
