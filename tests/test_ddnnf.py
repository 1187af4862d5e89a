"""The d-DNNF compiler (doorlog.kc.ddnnf) against the BDD compiler and brute force.

Random formulas are built directly (weighted variables, stratified and cyclic
atom definitions, exactly-one groups, indicators, roots); their reference
semantics is enumeration of every assignment with the stratified least model
computed world by world.  Circuit properties (smooth, decomposable,
deterministic) are checked on truth tables: a node's models are an int whose
bit ``a`` is its value under assignment ``a``.
"""

from __future__ import annotations

import itertools
import json
import sys

import numpy as np
import pytest
from conftest import SHARED, shared_dir
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from doorlog import DoorlogError, NegativeCycle, Program
from doorlog.kc.circuit import NodeLimitExceeded, compile
from doorlog.kc.ddnnf import DDNNFCircuit
from doorlog.kc.ddnnf.cnf import UnfoldBudget
from doorlog.kc.formula import Formula
from doorlog.kc.nnf import AND, LIT_FALSE, LIT_TRUE, OR

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
UNDEFINED = 99
"""A node that is neither a variable nor a defined atom: false."""
ATOM = 100
"""Atom ``j`` is node ``ATOM + j``; variable ``i`` of the program is node ``i + 1``."""

# ----------------------------------------------------------------------------- conformance

EXPECTED_FILE = SHARED / "conformance" / "expected.json"
EXPECTED = json.loads(EXPECTED_FILE.read_text()) if EXPECTED_FILE.exists() else {}
NAMES = sorted(EXPECTED) or ["<no corpus>"]


def _answers(path, knowledge: str):
    try:
        return Program.from_file(path).query(knowledge=knowledge)
    except DoorlogError as error:
        return type(error).__name__


@pytest.mark.parametrize("name", NAMES)
def test_conformance_programs_agree_with_bdd(name: str) -> None:
    corpus = shared_dir("conformance")
    expected = _answers(corpus / name, "bdd")
    got = _answers(corpus / name, "ddnnf")
    if isinstance(expected, str):
        assert got == expected
        return
    assert set(got) == set(expected)
    for atom, probability in expected.items():
        assert got[atom] == pytest.approx(probability, abs=1e-9), atom


# ----------------------------------------------------------------------------- random formulas

WEIGHTS = st.sampled_from([0.0, 0.1, 0.25, 0.5, 0.7, 0.9, 1.0, 1.5])


@st.composite
def formulas(draw, max_vars: int = 5, max_atoms: int = 5):
    """(formula, strata): strata list the atoms bottom-up for the least model."""
    formula = Formula()
    for i in range(draw(st.integers(1, max_vars))):
        formula.add_variable((draw(WEIGHTS), draw(WEIGHTS)), f"x{i}")
        formula.variable_of[i + 1] = i
    program_vars = formula.variable_count
    levels = sorted(draw(st.lists(st.integers(0, 2), max_size=max_atoms)))
    atoms = [ATOM + j for j in range(len(levels))]
    for atom, level in zip(atoms, levels, strict=True):
        same_or_lower = [a for a, lv in zip(atoms, levels, strict=True) if lv <= level]
        lower = [a for a, lv in zip(atoms, levels, strict=True) if lv < level]
        positive = st.sampled_from(list(range(1, program_vars + 1)) + same_or_lower
                                   + [UNDEFINED])
        negative = st.sampled_from(list(range(1, program_vars + 1)) + lower + [UNDEFINED])
        literal = st.one_of(positive, negative.map(lambda node: -node))
        bodies = draw(st.lists(st.lists(literal, max_size=3).map(tuple), max_size=3))
        formula.definitions[atom] = bodies
    strata = [[a for a, lv in zip(atoms, levels, strict=True) if lv == level]
              for level in range(3)]
    nodes = list(range(1, program_vars + 1)) + atoms + [UNDEFINED]
    any_literal = st.sampled_from(nodes).flatmap(lambda n: st.sampled_from([n, -n]))
    free = list(range(program_vars))
    for _ in range(draw(st.integers(0, 2))):
        if len(free) < 1:
            break
        size = draw(st.integers(1, min(3, len(free))))
        members = draw(st.permutations(free))[:size]
        free = [v for v in free if v not in members]
        formula.groups.append(sorted(members))
    for _ in range(draw(st.integers(0, 2))):
        var = formula.add_variable((draw(WEIGHTS), draw(WEIGHTS)), ("observed", 0))
        formula.indicators.append((var, draw(any_literal)))
    for k in range(draw(st.integers(1, 3))):
        formula.roots[f"r{k}"] = tuple(draw(st.lists(any_literal, max_size=3)))
    return formula, strata


def least_model(formula: Formula, strata: list[list[int]], world: tuple[bool, ...]):
    """Truth of literals in the world: the stratified least model, stratum by stratum."""
    value: dict[int, bool] = {}

    def holds(lit: int) -> bool:
        node = abs(lit)
        var = formula.variable_of.get(node)
        truth = world[var] if var is not None else value.get(node, False)
        return truth if lit > 0 else not truth

    for stratum in strata:
        changed = True
        while changed:
            changed = False
            for atom in stratum:
                if not value.get(atom) and any(all(holds(lit) for lit in body)
                                               for body in formula.definitions[atom]):
                    value[atom] = True
                    changed = True
    return holds


def models(formula: Formula, strata: list[list[int]]) -> dict[str, list[tuple[bool, ...]]]:
    """Per root, the assignments satisfying it together with the groups and indicators."""
    found: dict[str, list] = {name: [] for name in formula.roots}
    for world in itertools.product([False, True], repeat=formula.variable_count):
        holds = least_model(formula, strata, world)
        if any(sum(world[v] for v in group) != 1 for group in formula.groups):
            continue
        if any(world[v] != holds(lit) for v, lit in formula.indicators):
            continue
        for name, lits in formula.roots.items():
            if all(holds(lit) for lit in lits):
                found[name].append(world)
    return found


def brute_force(formula: Formula, strata: list[list[int]], weights=None) -> dict[str, float]:
    weights = weights or formula.weights
    return {name: sum(np.prod([weights[v][bit] for v, bit in enumerate(world)])
                      for world in worlds)
            for name, worlds in models(formula, strata).items()}


def _approx(expected: float):
    return pytest.approx(expected, rel=1e-9, abs=1e-9)


@SETTINGS
@given(formulas())
def test_random_formulas_count_like_bdd_and_brute_force(case) -> None:
    formula, strata = case
    expected = brute_force(formula, strata)
    ddnnf, bdd = compile(formula, "ddnnf"), compile(formula, "bdd")
    for name in formula.roots:
        assert ddnnf.wmc(name) == _approx(expected[name]), name
        assert bdd.wmc(name) == _approx(expected[name]), name


def test_indicator_on_a_cyclic_atom() -> None:
    """A cyclic atom observed only through an indicator (the BDD once left it unsolved)."""
    formula = Formula(weights=[(0.5, 0.5), (0.0, 1.0)], labels=["x0", ("observed", 103)],
                      variable_of={1: 0}, definitions={103: [(1,), (103,)]},
                      roots={"r0": ()}, indicators=[(1, 103)])
    assert compile(formula, "ddnnf").wmc("r0") == pytest.approx(0.5)
    assert compile(formula, "bdd").wmc("r0") == pytest.approx(0.5)


@SETTINGS
@given(formulas(max_vars=4, max_atoms=6))
def test_stage_unrolling_counts_like_brute_force(case) -> None:
    """With no budget for proof unfolding, cyclic sets are unrolled into stages."""
    formula, strata = case
    expected = brute_force(formula, strata)
    circuit = DDNNFCircuit(formula, unfold=UnfoldBudget(copies=0, copies_per_atom=0))
    for name in formula.roots:
        assert circuit.wmc(name) == _approx(expected[name]), name


@SETTINGS
@given(formulas(max_vars=5, max_atoms=4), st.lists(st.tuples(WEIGHTS, WEIGHTS), min_size=7,
                                                   max_size=7))
def test_other_weights_count_like_brute_force(case, weights) -> None:
    formula, strata = case
    weights = weights[:formula.variable_count]
    expected = brute_force(formula, strata, weights)
    circuit = compile(formula, "ddnnf")
    for name in formula.roots:
        assert circuit.wmc(name, weights) == _approx(expected[name]), name


# ----------------------------------------------------------------------------- structure


def truth_tables(nnf, roots: list[int], num_vars: int) -> tuple[dict[int, int], dict]:
    """Per node below ``roots``: its models (bit ``a`` for assignment ``a``) and variables."""
    full = (1 << (1 << num_vars)) - 1
    var_mask = [sum(1 << a for a in range(1 << num_vars) if (a >> i) & 1)
                for i in range(num_vars)]
    table: dict[int, int] = {}
    variables: dict[int, frozenset[int]] = {}
    for node in nnf.below(roots):
        kind, kids = nnf.kinds[node], nnf.children[node]
        if kind == LIT_TRUE:
            table[node], variables[node] = var_mask[nnf.vars[node]], frozenset([nnf.vars[node]])
            continue
        if kind == LIT_FALSE:
            table[node] = full & ~var_mask[nnf.vars[node]]
            variables[node] = frozenset([nnf.vars[node]])
            continue
        variables[node] = frozenset().union(*(variables[k] for k in kids))
        if kind == AND:
            table[node] = full
            for kid in kids:
                table[node] &= table[kid]
        else:
            table[node] = 0
            for kid in kids:
                table[node] |= table[kid]
    return table, variables


@pytest.mark.parametrize("knowledge", ["ddnnf", "bdd"])
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(max_vars=4, max_atoms=4))
def test_circuits_are_smooth_decomposable_deterministic(knowledge, case) -> None:
    """Also the BDD's d-DNNF, whose atom variables sit between the formula's."""
    formula, strata = case
    circuit = compile(formula, knowledge)
    nnf, roots = circuit.to_nnf()
    n = formula.variable_count
    table, variables = truth_tables(nnf, list(roots.values()), n)
    for node in table:
        kids = nnf.children[node]
        if nnf.kinds[node] <= LIT_FALSE:
            assert nnf.vars[node] < n  # no auxiliary variable is left
        elif nnf.kinds[node] == AND:
            assert sum(len(variables[k]) for k in kids) == len(variables[node])
        elif nnf.kinds[node] == OR:
            assert all(variables[k] == variables[node] for k in kids)
            for a, b in itertools.combinations(kids, 2):
                assert table[a] & table[b] == 0
    for name, worlds in models(formula, strata).items():
        node = roots[name]
        if node != nnf.false:
            assert variables[node] == frozenset(range(n))
        expected = sum(1 << sum(bit << i for i, bit in enumerate(world)) for world in worlds)
        assert table[node] == expected


@pytest.mark.parametrize("knowledge", ["ddnnf", "bdd"])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), st.integers(0, 2 ** 32 - 1))
def test_batched_counts_equal_row_by_row(knowledge, case, seed) -> None:
    formula, _ = case
    circuit = compile(formula, knowledge)
    rng = np.random.default_rng(seed)
    w1 = rng.uniform(0.0, 1.0, (4, formula.variable_count))
    w0 = rng.uniform(0.0, 1.0, (4, formula.variable_count))
    w1[0, 0] = 0.0
    for name in formula.roots:
        batch = circuit.wmc_batch(w1, w0, root=name)
        rows = [circuit.wmc(name, list(zip(w0[r], w1[r], strict=True))) for r in range(4)]
        assert batch == pytest.approx(rows, rel=1e-9, abs=1e-12)


def test_size_dot_and_shared_roots() -> None:
    formula = Formula()
    for i in range(3):
        formula.add_variable((0.5, 0.5), f"x{i}")
        formula.variable_of[i + 1] = i
    formula.definitions[ATOM] = [(1, 2), (-1, 3)]
    formula.roots = {"a": (ATOM,), "not a": (-ATOM,), "all": ()}
    circuit = compile(formula, "ddnnf")
    nnf, roots = circuit.to_nnf()
    assert circuit.size().nodes == len(nnf.below(roots.values()))
    assert circuit.size().edges == nnf.edge_count(roots.values())
    assert circuit.wmc("a") + circuit.wmc("not a") == pytest.approx(circuit.wmc("all"))
    dot = circuit.to_dot()
    assert dot.startswith("digraph") and '"not a"' in dot and "x2" in dot


def test_large_exactly_one_group() -> None:
    """Groups past the pairwise limit use a chain of prefix ORs (auxiliary gates)."""
    formula = Formula()
    for i in range(9):
        formula.add_variable((1.0, 0.05 + 0.1 * i), f"x{i}")
        formula.variable_of[i + 1] = i
    formula.groups.append(list(range(8)))
    formula.definitions[ATOM] = [(2,), (5, 9), (-9, 8)]
    formula.roots = {"a": (ATOM,), "not a": (-ATOM,), "all": ()}
    expected = brute_force(formula, [[ATOM]])
    circuit = compile(formula, "ddnnf")
    for name in formula.roots:
        assert circuit.wmc(name) == _approx(expected[name]), name


def test_cache_tells_apart_residuals_of_the_same_clauses() -> None:
    """Under ``-g`` the clause of ``g = x1 & x2 & x3`` keeps different literals per root."""
    formula = Formula()
    for i, p in enumerate((0.2, 0.5, 0.9)):
        formula.add_variable((1 - p, p), f"x{i}")
        formula.variable_of[i + 1] = i
    formula.definitions[ATOM] = [(1, 2, 3)]
    formula.roots = {"a": (-ATOM, 1), "b": (-ATOM, 3)}
    circuit = compile(formula, "ddnnf")
    assert circuit.wmc("a") == pytest.approx(0.2 * (1 - 0.5 * 0.9))
    assert circuit.wmc("b") == pytest.approx(0.9 * (1 - 0.2 * 0.5))


# ----------------------------------------------------------------------------- limits


def parity_chain(n: int) -> Formula:
    """``a_i = (a_{i-1} <=> x_i)``: one long chain of gates."""
    formula = Formula()
    for i in range(n):
        formula.add_variable((0.4, 0.6), f"x{i}")
        formula.variable_of[i + 1] = i
    formula.definitions[ATOM] = [(1,)]
    for i in range(1, n):
        formula.definitions[ATOM + i] = [(ATOM + i - 1, i + 1), (-(ATOM + i - 1), -(i + 1))]
    formula.roots = {"top": (ATOM + n - 1,)}
    return formula


def parity_probability(n: int) -> float:
    p = 0.6
    for _ in range(1, n):
        p = 0.6 * p + 0.4 * (1 - p)
    return p


def test_thousands_of_variables() -> None:
    circuit = compile(parity_chain(1500), "ddnnf")
    assert circuit.wmc("top") == pytest.approx(parity_probability(1500), abs=1e-12)


def test_deep_search_needs_no_python_recursion() -> None:
    """Peeling the chain from its top nests 400 components; the stack is explicit."""
    depth = 0
    frame = sys._getframe()
    while frame is not None:
        depth, frame = depth + 1, frame.f_back
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(depth + 120)
    try:
        circuit = DDNNFCircuit(parity_chain(400), span_min=10 ** 9)  # never cut in the middle
    finally:
        sys.setrecursionlimit(limit)
    assert circuit.wmc("top") == pytest.approx(parity_probability(400), abs=1e-12)


def test_long_cycle() -> None:
    """A ring of 300 atoms, each true by its own fact or by its successor and an edge."""
    n = 300
    formula = Formula()
    for i in range(2 * n):
        formula.add_variable((0.9, 0.1) if i < n else (0.2, 0.8), f"v{i}")
        formula.variable_of[i + 1] = i
    for i in range(n):
        formula.definitions[ATOM + i] = [(i + 1,), (ATOM + (i + 1) % n, n + i + 1)]
    formula.roots = {"r0": (ATOM,), "r7": (ATOM + 7,)}
    ddnnf, bdd = compile(formula, "ddnnf"), compile(formula, "bdd")
    for name in formula.roots:
        assert ddnnf.wmc(name) == pytest.approx(bdd.wmc(name), abs=1e-9)


def test_node_limit_and_negative_cycle() -> None:
    with pytest.raises(NodeLimitExceeded):
        compile(parity_chain(50), "ddnnf", node_limit=20)
    formula = parity_chain(3)
    formula.definitions[ATOM + 5] = [(-(ATOM + 6),)]
    formula.definitions[ATOM + 6] = [(ATOM + 5, 1)]
    formula.roots["loop"] = (ATOM + 5,)
    with pytest.raises(NegativeCycle):
        compile(formula, "ddnnf")


def test_on_limit_lets_the_search_go_on() -> None:
    reached: list[int] = []

    def raise_by_fifty(limit: int) -> int:
        reached.append(limit)
        return limit + 50

    circuit = compile(parity_chain(200), "ddnnf", node_limit=20, on_limit=raise_by_fifty)
    assert len(reached) > 2 and reached == sorted(reached)
    assert circuit.wmc("top") == pytest.approx(parity_probability(200), abs=1e-12)
    with pytest.raises(NodeLimitExceeded):
        compile(parity_chain(200), "ddnnf", node_limit=20, on_limit=lambda limit: limit)


def test_the_node_limit_counts_the_search_work_too() -> None:
    """Peeling a chain from one end analyses the rest at every step: far more clauses
    than nodes, and a limit on nodes alone would not bound that time."""
    peeled = DDNNFCircuit(parity_chain(300), span_min=10 ** 9)
    nodes = len(peeled.nnf)
    with pytest.raises(NodeLimitExceeded):
        DDNNFCircuit(parity_chain(300), node_limit=nodes + 1, span_min=10 ** 9)


# ----------------------------------------------------------------------------- programs

PROGRAMS = [
    ("0.3::a. 0.4::b. c :- a. c :- b. query(c).", {"c": 0.58}),
    ("0.4::a. b :- \\+a. query(b).", {"b": 0.6}),
    ("0.2::x; 0.3::y; 0.5::z. q :- x. q :- z. query(q). query(y).", {"q": 0.7, "y": 0.3}),
    ("0.2::x; 0.3::y; 0.5::z. q :- x. q :- z. evidence(q). query(x).", {"x": 0.2 / 0.7}),
    ("0.3::a. 0.6::b. c :- a, b. evidence(c, false). query(a).", {"a": 0.12 / 0.82}),
    ("0.5::e(1,2). 0.5::e(2,1). p(X,Y) :- e(X,Y). p(X,Y) :- e(X,Z), p(Z,Y). "
     "query(p(1,1)). query(p(1,2)).", {"p(1,1)": 0.25, "p(1,2)": 0.5}),
    ("0.1::burglary. 0.2::earthquake. "
     "0.9::alarm :- burglary. 0.8::alarm :- earthquake. "
     "evidence(alarm). query(burglary).",
     {"burglary": 0.1 * (1 - 0.1 * (1 - 0.2 * 0.8))
      / (0.1 * (1 - 0.1 * (1 - 0.2 * 0.8)) + 0.9 * 0.2 * 0.8)}),
]


@pytest.mark.parametrize(("text", "expected"), PROGRAMS)
def test_programs_with_known_answers(text: str, expected: dict[str, float]) -> None:
    got = Program.from_string(text).query(knowledge="ddnnf")
    assert got == pytest.approx(expected, abs=1e-12)
