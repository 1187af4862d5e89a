"""Variable orders: what each heuristic promises, and that the answers never depend on it."""

from __future__ import annotations

import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from doorlog import InvalidArgument, Program
from doorlog.compilation import Attempt, Portfolio
from doorlog.compilation.orders import ORDERS, _centre_of_gravity, _span, choice_order
from doorlog.compilation.translate import ChoiceVariable, formula_for
from doorlog.grounding.engine import Grounder
from doorlog.inference import Observation, conditional_probabilities
from doorlog.kc.bdd_compiler import BDDCircuit
from doorlog.parser import parse_term


def grid_text(n: int) -> str:
    facts = []
    for r in range(n):
        for c in range(n):
            here = r * n + c
            for there in ([here + 1] if c + 1 < n else []) + ([here + n] if r + 1 < n else []):
                facts.append(f"0.6::edge({here},{there}). 0.4::edge({there},{here}).")
    return "\n".join(facts) + f"""
path(X,Y) :- edge(X,Y).
path(X,Y) :- edge(X,Z), path(Z,Y).
query(path(0,{n * n - 1})).
"""


def ground(text: str, *queries: str):
    """The ground program of ``queries``, its relevant nodes and the queries' nodes."""
    grounder = Grounder(Program.from_string(text).db)
    roots = [abs(lit) for q in queries for _, lit in grounder.solve(parse_term(q)) if lit]
    return grounder.program, grounder.program.relevant_nodes(roots), roots


def test_deepest_keeps_both_directions_of_a_grid_edge_adjacent() -> None:
    gp, nodes, roots = ground(grid_text(3), "path(0,8)")
    labels = [str(gp.choices[c].label) for c in choice_order(gp, nodes, roots, "deepest")]
    pairs = [tuple(sorted(map(int, re.findall(r"\d+", label)))) for label in labels]
    assert len(pairs) == 24
    assert all(pairs[i] == pairs[i + 1] for i in range(0, len(pairs), 2))


def test_every_order_gives_each_annotated_disjunction_adjacent_heads() -> None:
    text = """0.2::a(X); 0.3::b(X); 0.1::c(X) :- n(X).
    n(1). n(2). 0.5::s(1,2). 0.5::s(2,1).
    r(X) :- a(X). r(X) :- s(X,Y), b(Y), r(Y). query(r(1)). query(r(2))."""
    gp, nodes, roots = ground(text, "r(1)", "r(2)")
    for order in ORDERS:
        sequence = choice_order(gp, nodes, roots, order)
        assert sorted(sequence) == sorted(n for n in nodes if n in gp.choices)
        for group in gp.groups:
            spots = sorted(sequence.index(m) for m in group.members)
            assert spots == list(range(spots[0], spots[0] + len(spots)))


def test_unknown_order_is_an_error() -> None:
    gp, nodes, roots = ground("0.5::a.", "a")
    with pytest.raises(InvalidArgument, match="Unknown variable order 'random'"):
        choice_order(gp, nodes, roots, "random")


@pytest.mark.parametrize("order", ORDERS)
def test_the_answer_does_not_depend_on_the_order(order: str) -> None:
    text = grid_text(3) + "evidence(path(4,8))."
    expected = Program.from_string(text).query()
    grounder = Grounder(Program.from_string(text).db)
    query, seen = (grounder.literal(parse_term(atom)) for atom in ("path(0,8)", "path(4,8)"))
    got = conditional_probabilities(grounder.program, {"path(0,8)": query},
                                    [Observation("path(4,8)", seen, True)],
                                    portfolio=Portfolio(plain=(Attempt(order),)))
    assert got == pytest.approx(expected, abs=1e-12)


def test_formula_numbers_variables_in_choice_order() -> None:
    gp, nodes, roots = ground(grid_text(2), "path(0,3)")
    formula = formula_for(gp, nodes, {"q": tuple(roots)}, "deepest")
    expected = [ChoiceVariable(c, gp.choices[c].label)
                for c in choice_order(gp, nodes, roots, "deepest")]
    assert formula.labels == expected and formula.order == "deepest"


groups_strategy = st.lists(st.sets(st.integers(0, 19), min_size=2, max_size=6),
                           min_size=1, max_size=15)


@given(groups_strategy, st.permutations(list(range(20))))
def test_centre_of_gravity_never_widens_the_order(groups, start) -> None:
    refined = _centre_of_gravity(list(start), groups)
    assert sorted(refined) == list(range(20))
    lists = [list(g) for g in groups]
    before = _span({v: i for i, v in enumerate(start)}, lists)
    assert _span({v: i for i, v in enumerate(refined)}, lists) <= before


def test_deepest_keeps_a_naive_bayes_class_above_its_features() -> None:
    # Every feature's CPT reads the class: FORCE alone would pull the class
    # heads to the middle of the order, where every feature above them must
    # be remembered per class.
    cpts = "\n".join(f"0.{f + 1}::feat({f}) :- cls(c{c})." for f in range(6) for c in range(3))
    text = "0.2::cls(c0); 0.3::cls(c1); 0.5::cls(c2).\n" + cpts
    gp, nodes, roots = ground(text, *(f"feat({f})" for f in range(6)))
    labels = [str(gp.choices[c].label) for c in choice_order(gp, nodes, roots, "deepest")]
    first = labels.index("cls(c0)")
    assert labels[first:first + 3] == ["cls(c0)", "cls(c1)", "cls(c2)"]
    assert first <= 3  # at most one feature's choices above the class


FINDALL_RULE = """0.05::b(X) :- d(X).
0.25::c(X) :- d(X).
0.25::g :- c(X), findall(Y, b(Y), L).
"""
"""tools/fuzz/BUGS.md B1: the rule's choice is drawn per (X, L), one per body, each body
testing every ``b(Y)``; findall always succeeds with exactly one L, so
P(g) = 1 - (1 - 0.25 * 0.25) ** n for n values of d."""

B1_NODE_LIMIT = 20_000
"""Far above what the fixed order builds (under 1,000 nodes for four d's), far
below what the old one did (past 20,000 nodes for three d's, 1.5 GB for four)."""


def bdd_answers(text: str, roots: dict[str, tuple[str, ...]], order: str = "deepest"):
    """The BDD's value of each conjunction in ``roots``, built within ``B1_NODE_LIMIT``."""
    atoms = sorted({atom for conjunction in roots.values() for atom in conjunction})
    gp, nodes, lits = ground(text, *atoms)
    node = dict(zip(atoms, lits, strict=True))
    formula = formula_for(gp, nodes, {name: tuple(node[a] for a in atoms)
                                      for name, atoms in roots.items()}, order)
    circuit = BDDCircuit(formula, node_limit=B1_NODE_LIMIT)
    return {name: circuit.wmc(name) for name in roots}


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("n", [3, 4])
def test_rule_choices_go_below_the_findall_choices_they_depend_on(n: int, order: str) -> None:
    domain = " ".join(f"d({i})." for i in range(1, n + 1))
    answers = bdd_answers(domain + "\n" + FINDALL_RULE, {"g": ("g",)}, order)
    assert answers["g"] == pytest.approx(1 - (1 - 0.25 * 0.25) ** n, abs=1e-12)


def test_a_topic_shared_by_many_words_dominates_no_word_rule() -> None:
    """A noisy-or: each word's rules, one per topic, stay together (hung below their
    topics, every word spread over the whole order and the BDD of all words grew
    past a hundred thousand nodes)."""
    topics, words = 4, 12
    text = "".join(f"0.3::class(t{t}).\n" for t in range(topics)) + "".join(
        f"0.1::word(w{w}).\n" + "".join(f"0.{t + 2}::word(w{w}) :- class(t{t}).\n"
                                          for t in range(topics))
        for w in range(words))
    every = tuple(f"word(w{w})" for w in range(words))
    answers = bdd_answers(text, {"all": every}, "deepest")
    expected = Program.from_string(text + "q :- " + ", ".join(every) + ".\n").query(
        ["q"], knowledge="ddnnf")
    assert answers["all"] == pytest.approx(expected["q"], rel=1e-9)


def test_the_issues_findall_program_through_a_cycle_compiles_small() -> None:
    """Issue 12's 9-line program: both r10 rules need b0, so P(b0 | r10(2)) = 1."""
    text = """d(1). d(2). d(3).
    0.25::b0; 0.1::b0_1; 0.3::b0_2.
    0.05::b1(X) :- d(X).
    0.9::b2(X) :- d(X).
    r10(X) :- d(X), r10(Z), b0, \\+ b1(1).
    1/3::r10(X) :- d(X), b0, b1(Z), findall(Y, b2(Y), L), L \\= []."""
    answers = bdd_answers(text, {"both": ("b0", "r10(2)"), "evidence": ("r10(2)",)})
    assert 0 < answers["evidence"] < 0.25
    assert answers["both"] / answers["evidence"] == pytest.approx(1, abs=1e-12)
    expected = Program.from_string(text).query(["r10(2)"], knowledge="ddnnf")
    assert answers["evidence"] == pytest.approx(expected["r10(2)"], abs=1e-12)
