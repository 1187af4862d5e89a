"""The compilation layer and the circuit interface's contracts: attempts, cache, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from doorlog import InvalidArgument, Program
from doorlog.compilation import Attempt, CircuitCache, Portfolio, formula_for
from doorlog.compilation.portfolio import PLAIN, PROBES
from doorlog.compilation.translate import factor_common_literals, inline_conjunctions
from doorlog.errors import CompileLimitError
from doorlog.grounding.engine import Grounder
from doorlog.grounding.ground_program import GroundProgram
from doorlog.kc.analysis import cyclic_atoms
from doorlog.kc.bdd_compiler import BDDCircuit
from doorlog.kc.circuit import compile
from doorlog.kc.ddnnf import DDNNFCircuit
from doorlog.lfi import learn
from doorlog.lfi.groups import ExampleGroup
from doorlog.lfi.parameters import find_parameters
from doorlog.parser import parse_term

CYCLE = ("0.6::e(0,1). 0.4::e(1,0). 0.6::e(1,2). 0.5::e(0,2). 0.3::e(2,0)."
         " p(X,Y) :- e(X,Y). p(X,Y) :- e(X,Z), p(Z,Y).")


def ground(text: str, *atoms: str) -> tuple[GroundProgram, list[int], list[int]]:
    grounder = Grounder(Program.from_string(text).db)
    literals = [grounder.literal(parse_term(atom)) for atom in atoms]
    return grounder.program, grounder.program.relevant_nodes(literals), literals


def test_attempts_over_budget_fall_back_to_the_last_and_record_its_order() -> None:
    program, nodes, (lit,) = ground(CYCLE, "p(0,2)")
    tight = Portfolio(plain=(Attempt("deepest", 3), Attempt("discovery", 3), Attempt("zipper")))
    circuit = tight.compile(program, nodes, {"q": (lit,)}, "bdd")
    plain = Portfolio().compile(program, nodes, {"q": (lit,)}, "bdd")
    assert (circuit.order, plain.order) == ("zipper", "deepest")
    # p(0,2): the edge 0->2, or 0->1->2 (the cycle back adds nothing)
    assert circuit.wmc("q") == pytest.approx(1 - 0.5 * (1 - 0.6 * 0.6), abs=1e-12)
    assert plain.wmc("q") == pytest.approx(circuit.wmc("q"), abs=1e-12)


def test_the_attempts_depend_on_the_compiler_and_on_observed_atoms() -> None:
    portfolio = Portfolio()
    assert portfolio.attempts(BDDCircuit, observed=False) == PLAIN
    assert portfolio.attempts(BDDCircuit, observed=True, prefer="zipper") == (
        Attempt("zipper", portfolio.preferred_budget), *PROBES)
    # the d-DNNF's size does not follow the variable order: one unlimited attempt
    assert portfolio.attempts(DDNNFCircuit, observed=True, prefer="zipper") == PLAIN[-1:]


def test_a_portfolio_must_end_without_a_node_limit() -> None:
    with pytest.raises(InvalidArgument, match="last of the plain attempts"):
        Portfolio(plain=(Attempt("deepest", 10),)).attempts(BDDCircuit, observed=False)
    with pytest.raises(InvalidArgument, match="last of the probes attempts"):
        Portfolio(probes=()).attempts(DDNNFCircuit, observed=True)


def test_a_full_cache_drops_the_least_recently_used_circuit() -> None:
    cache = CircuitCache(capacity=1)
    first, second = (Program.from_string(text)
                     for text in ("0.3::a. 0.4::c. b :- a, c.", "0.3::a."))
    for program, atom in ((first, "b"), (second, "a"), (first, "b")):
        grounder = Grounder(program.db)
        lit = grounder.literal(parse_term(atom))
        nodes = grounder.program.relevant_nodes([lit])
        cache.compile(grounder.program, nodes, {"q": (lit,)}, "bdd")
    assert cache.compilations == 3 and len(cache) == 1


@pytest.mark.parametrize("knowledge", ["bdd", "ddnnf"])
def test_circuits_reject_unknown_roots_and_weights_of_the_wrong_size(knowledge: str) -> None:
    program, nodes, (lit,) = ground(CYCLE, "p(0,2)")
    circuit = compile(formula_for(program, nodes, {"q": (lit,)}), knowledge)
    with pytest.raises(InvalidArgument, match="No root named 'r'"):
        circuit.wmc("r")
    with pytest.raises(InvalidArgument):
        circuit.wmc("q", [(0.5, 0.5)])
    with pytest.raises(InvalidArgument, match="No root named 'r'"):
        circuit.wmc_batch(np.full((1, circuit.formula.variable_count), 0.5), root="r")
    with pytest.raises(InvalidArgument, match="shape"):
        circuit.wmc_batch(np.full((1, 1), 0.5), root="q")


def test_an_extended_ground_program_leaves_the_original_as_it_was() -> None:
    program, _, (lit,) = ground("0.3::a. b :- a.", "b")
    before = (dict(program.bodies), dict(program.atom_labels))
    copy = program.extended()
    extra = copy.atom_node("extra")
    copy.add_body(extra, (lit,))
    assert (dict(program.bodies), dict(program.atom_labels)) == before
    assert extra not in program.bodies and copy.choices is program.choices


def test_example_groups_add_their_body_atoms_to_their_own_programs() -> None:
    model = Program.from_string("t(_)::h(X) :- b(X), c. 0.5::b(1). 0.5::b(2). 0.5::c.")
    parameters, _ = find_parameters(model.db)
    grounder = Grounder(model.db, learnable={i: p.value for i, p in parameters.items()})
    shared = grounder.program
    groups = []
    for atom in ("h(1)", "h(2)"):
        lit = grounder.literal(parse_term(atom))
        groups.append(ExampleGroup(shared, (lit,), np.array([[1]], dtype=np.int8),
                                   np.ones(1), [[atom]], parameters, "bdd", CircuitCache()))
    assert not any(isinstance(label, tuple) and label[0] == "$lfi_body"
                   for label in shared.atom_labels.values())
    assert all(group.program is not shared for group in groups)


def test_a_program_from_a_string_gets_its_learnt_text() -> None:
    text = "% prior\nt(0.5)::a.\n"
    result = learn(Program.from_string(text), [{"a": True}, {"a": True}, {"a": False}])
    assert result.program_text == f"% prior\n{result.weights['a']!r}::a.\n"
    named = learn(Program.from_string(text, name="model.pl"), [{"a": True}])
    assert named.program_text == "% prior\n1.0::a.\n"


def chain_text(k: int) -> str:
    """Issue 12's probabilistic chain: p(K) needs every s(N), so P = 0.99 ** K."""
    return (f"0.99::s(N) :- between(1, {k}, N). p(0)."
            " p(N) :- N > 0, s(N), M is N-1, p(M).")


@pytest.mark.parametrize("knowledge", ["bdd", "ddnnf"])
def test_a_chain_is_one_conjunction_built_in_linear_size(knowledge: str) -> None:
    """Link by link, each s(N) under p(N-1) rebuilt it: 45,151 BDD nodes for K=300."""
    program, nodes, (lit,) = ground(chain_text(300), "p(300)")
    formula = formula_for(program, nodes, {"q": (lit,)})
    assert list(formula.definitions) == [lit]
    assert len(formula.definitions[lit][0]) == 300
    circuit = compile(formula, knowledge, node_limit=5_000)
    assert circuit.wmc("q") == pytest.approx(0.99 ** 300, rel=1e-12)


def test_only_one_body_atoms_used_once_positively_and_off_cycles_are_spliced() -> None:
    definitions = {
        10: [(1, 11, 15)],      # kept (a root)
        11: [(2, 12)],          # used once: spliced, and 12 inside it
        12: [(3,)],
        13: [(4,), (5,)],       # two bodies
        14: [(6,)],             # used negatively
        15: [(7,)],             # used twice
        16: [(13, -14, 15, 17)],
        17: [(8, 18)],          # on a cycle with 18
        18: [(17,)],
    }
    result = inline_conjunctions(definitions, {10, 16}, cyclic_atoms(definitions))
    assert result == {10: [(1, 2, 3, 15)], 13: [(4,), (5,)], 14: [(6,)], 15: [(7,)],
                      16: [(13, -14, 15, 17)], 17: [(8, 18)], 18: [(17,)]}


def or_chain_text(k: int) -> str:
    """A recursion after a choice of alternatives: p(1) needs s(N) or e(N) at every N."""
    return (f"0.5::s(N) :- between(1, {k}, N). 0.5::e(N) :- between(1, {k}, N)."
            f" p(N) :- N > {k}. p(N) :- N =< {k}, (s(N) ; e(N)), M is N + 1, p(M).")


@pytest.mark.parametrize("knowledge", ["bdd", "ddnnf"])
def test_a_chain_of_alternatives_is_one_conjunction_built_in_linear_size(knowledge: str) -> None:
    """Unfactored, p(M) was in both bodies of p(N), never spliced, and each link's BDD
    was built apart below the last: 270,599 BDD nodes for K=300."""
    program, nodes, (lit,) = ground(or_chain_text(300), "p(1)")
    formula = formula_for(program, nodes, {"q": (lit,)})
    assert len(formula.definitions[lit]) == 1 and len(formula.definitions[lit][0]) == 300
    circuit = compile(formula, knowledge, node_limit=5_000)
    assert circuit.wmc("q") == pytest.approx(0.75 ** 300, rel=1e-12)


def test_the_literals_every_body_shares_are_factored_out() -> None:
    definitions = {
        10: [(1, 11, 2), (3, 11, 1)],   # 1 and 11 in both: 10 :- 1, 11, new; new :- 2 | 3
        11: [(4,), (5,)],               # nothing shared
        12: [(6, -7), (6,), (6, 8)],    # a body of shared literals only absorbs the rest
        13: [(9,)],                     # one body
        14: [(1, 15), (2, 15)],         # on a cycle with 15: left as it is
        15: [(14,), (3,)],
    }
    assert factor_common_literals(definitions, cyclic_atoms(definitions), first_free=100) == {
        10: [(1, 11, 100)], 100: [(2,), (3,)], 11: [(4,), (5,)], 12: [(6,)], 13: [(9,)],
        14: [(1, 15), (2, 15)], 15: [(14,), (3,)]}


def test_past_the_budget_the_other_compiler_answers_and_past_both_a_clean_error() -> None:
    program, nodes, (lit,) = ground(chain_text(300), "p(300)")
    roots = {"q": (lit,)}
    circuit = Portfolio(budget=1_000).compile(program, nodes, roots, "bdd")
    assert isinstance(circuit, DDNNFCircuit)  # the BDD needs about 1,500 nodes
    assert circuit.wmc("q") == pytest.approx(0.99 ** 300, rel=1e-12)
    assert isinstance(Portfolio(budget=None).compile(program, nodes, roots, "bdd"), BDDCircuit)
    program, nodes, (lit,) = ground(CYCLE, "p(0,2)")
    with pytest.raises(CompileLimitError, match=r"more than 5 circuit nodes with ddnnf and "
                       r"with bdd; raise the budget with --node-budget N"):
        Portfolio(budget=5).compile(program, nodes, {"q": (lit,)}, "ddnnf")


B20 = (Path(__file__).parents[1] / "tools" / "fuzz" / "bugs" / "B20-s2-00016.pl").read_text()
"""tools/fuzz/BUGS.md B20 (shrunk): the BDD of its cyclic unit's wide disjunctions
solves millions of subproblems; the d-DNNF needs about a thousand nodes."""

B18 = """
b0(1). b0(2). b0(3).
0.4::c3(X1); 0.6::c3(2) :- between(0,3,X1).
0.15::c3(X1); 0.15::c3(1) :- b0(X1), b0(X4), c3(X5).
0.6::d4(X1); 0.3::d4(1) :- c3(3), c3(X1).
"""
"""tools/fuzz/BUGS.md B18: the d-DNNF search analyses thousands of components, the BDD
is small."""


@pytest.mark.parametrize("text,atom,chosen,other,answered", [
    (B20, "f7(3,a)", "bdd", "ddnnf", DDNNFCircuit),
    (B18, "d4(1)", "ddnnf", "bdd", BDDCircuit),
])
def test_a_compiler_past_its_quick_budget_is_paused_while_the_other_tries(
        text, atom, chosen, other, answered) -> None:
    program, nodes, (lit,) = ground(text, atom)
    circuit = Portfolio().compile(program, nodes, {"q": (lit,)}, chosen)
    assert isinstance(circuit, answered)
    alone = Portfolio(budget=None).compile(program, nodes, {"q": (lit,)}, other)
    assert circuit.wmc("q") == pytest.approx(alone.wmc("q"), abs=1e-12)


def test_past_the_quick_tries_the_chosen_compiler_goes_on_where_it_was(monkeypatch) -> None:
    program, nodes, (lit,) = ground(CYCLE, "p(0,2)")
    monkeypatch.setattr(BDDCircuit, "quick_budget", 5)
    monkeypatch.setattr(DDNNFCircuit, "quick_budget", 1)
    circuit = Portfolio().compile(program, nodes, {"q": (lit,)}, "bdd")
    assert isinstance(circuit, BDDCircuit)
    assert circuit.bdd.node_limit in {5 << 2 * k for k in range(1, 8)}   # paused at 5, 20, ...
    assert circuit.wmc("q") == pytest.approx(1 - 0.5 * (1 - 0.6 * 0.6), abs=1e-12)
    alone = Portfolio(budget=None).compile(program, nodes, {"q": (lit,)}, "bdd")
    assert circuit.bdd.stats()["nodes"] == alone.bdd.stats()["nodes"]   # nothing rebuilt


def test_the_other_compiler_restarts_under_doubling_limits_until_one_finishes(
        monkeypatch) -> None:
    """tools/fuzz/BUGS.md B25: the other compiler needs a few times its quick budget.
    One quick try was not enough, and the chosen one then searched to the full budget
    (here the d-DNNF: B18's formula takes it more than 8,000 units)."""
    program, nodes, (lit,) = ground(B18, "d4(1)")
    roots = {"q": (lit,)}
    needed = Portfolio(budget=None).compile(program, nodes, roots, "bdd").bdd.stats()["nodes"]
    monkeypatch.setattr(BDDCircuit, "quick_budget", needed // 5)
    monkeypatch.setattr(DDNNFCircuit, "quick_budget", 100)
    limits: list[int | None] = []
    real = BDDCircuit.__init__

    def recorded(self, formula, node_limit=None, on_limit=None):
        limits.append(node_limit)
        real(self, formula, node_limit, on_limit)

    monkeypatch.setattr(BDDCircuit, "__init__", recorded)
    circuit = Portfolio().compile(program, nodes, roots, "ddnnf")
    assert isinstance(circuit, BDDCircuit)
    assert limits == [needed // 5 << k for k in range(len(limits))] and len(limits) >= 3
    alone = Portfolio(budget=None).compile(program, nodes, roots, "ddnnf")
    assert circuit.wmc("q") == pytest.approx(alone.wmc("q"), abs=1e-12)


def test_the_command_line_names_the_budget_it_ran_out_of(tmp_path, capsys) -> None:
    from doorlog.cli import main

    path = tmp_path / "cycle.pl"
    path.write_text(CYCLE + " query(p(0,2)).")
    assert main(["query", str(path), "--node-budget", "5"]) == 1
    assert capsys.readouterr().err.startswith("CompileLimitError: Compiling 8 ground nodes "
                                              "built more than 5 circuit nodes with bdd and")
    assert main(["query", str(path), "--node-budget", "0"]) == 0
    assert capsys.readouterr().out.startswith("p(0,2):")
