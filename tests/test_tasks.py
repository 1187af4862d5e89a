"""MPE and sampling against the possible worlds of small random programs, and their CLI."""

from __future__ import annotations

import itertools
import json
import math
import re

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_cli import doorlog, write
from worlds import RandomProgram, random_programs

from doorlog import InconsistentEvidenceError, Program

NOT = "\\+"


def relevant_weight(program: RandomProgram, model: set[str], relevant: set[str]) -> float:
    """The probability of a world's values of the ``relevant`` choices alone."""
    weight = math.prod((p if f in model else 1 - p)
                       for f, p in program.facts.items() if f in relevant)
    heads = [h for h in program.ad if h in relevant]
    if heads:
        chosen = [h for h in heads if h in model]
        weight *= program.ad[chosen[0]] if chosen else 1 - sum(program.ad[h] for h in heads)
    return weight


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_programs(), st.sampled_from(["bdd", "ddnnf"]))
def test_mpe_is_the_most_probable_world_with_the_evidence(program: RandomProgram,
                                                          knowledge: str) -> None:
    worlds = [(w, m) for w, m in program.worlds() if program.consistent(m)]
    p = Program.from_string(program.text())
    if not worlds:
        with pytest.raises(InconsistentEvidenceError):
            p.mpe(knowledge=knowledge)
        return
    explanation = p.mpe(knowledge=knowledge)
    chosen = dict(explanation.choices)
    relevant = set(chosen)
    assert relevant <= set(program.facts) | set(program.ad)
    best = max(relevant_weight(program, m, relevant) for _, m in worlds)
    assert explanation.probability == pytest.approx(best, rel=1e-9)
    assert list(explanation.queries) == program.queries
    # Some world with the evidence agrees with the answer on every choice and query.
    assert any(all((c in m) == v for c, v in chosen.items())
               and all((q in m) == v for q, v in explanation.queries.items())
               and relevant_weight(program, m, relevant) == pytest.approx(best, rel=1e-9)
               for _, m in worlds)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_programs(), st.sampled_from(["bdd", "ddnnf"]))
def test_samples_have_the_conditional_distribution(program: RandomProgram,
                                                   knowledge: str) -> None:
    worlds = [(w, m) for w, m in program.worlds() if program.consistent(m)]
    assume(sum(w for w, _ in worlds) > 0)
    n = 2000
    samples = Program.from_string(program.text()).sample(n, seed=11, knowledge=knowledge)
    for query, p in program.conditional().items():
        share = sum(s.queries[query] for s in samples) / n
        assert share == pytest.approx(p, abs=5 * math.sqrt(p * (1 - p) / n) + 1e-9)
    for s in samples:  # every sample is a world of the evidence
        assert any(all((q in m) == v for q, v in s.queries.items()) for _, m in worlds)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_programs())
def test_proofs_are_disjoint_imply_the_query_and_add_up_to_it(program: RandomProgram) -> None:
    worlds = [(w, m) for w, m in program.worlds() if program.consistent(m)]
    assume(sum(w for w, _ in worlds) > 0)
    z = sum(w for w, _ in worlds)
    found = Program.from_string(program.text()).explain()
    expected = program.conditional()
    for query, proofs in found.proofs.items():
        assert found.probabilities[query] == pytest.approx(expected[query], abs=1e-9)
        assert sum(p.probability for p in proofs) == pytest.approx(expected[query], abs=1e-9)
        chances = [p.probability for p in proofs]
        assert chances == sorted(chances, reverse=True)
        matches = [{i for i, (_, m) in enumerate(worlds)
                    if all((name in m) == value for name, value in proof.literals)}
                   for proof in proofs]
        for proof, matching in zip(proofs, matches, strict=True):
            assert sum(worlds[i][0] for i in matching) / z == pytest.approx(proof.probability,
                                                                             abs=1e-9)
            assert all(query in worlds[i][1] for i in matching)
        for a, b in itertools.combinations(matches, 2):  # no world of the evidence has both
            assert not a & b


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_programs(), st.sampled_from(["bdd", "ddnnf"]))
def test_map_is_the_most_probable_joint_value_of_the_queries(program: RandomProgram,
                                                             knowledge: str) -> None:
    worlds = [(w, m) for w, m in program.worlds() if program.consistent(m)]
    assume(sum(w for w, _ in worlds) > 0)
    z = sum(w for w, _ in worlds)
    joint: dict[tuple[bool, ...], float] = {}
    for w, m in worlds:
        key = tuple(q in m for q in program.queries)
        joint[key] = joint.get(key, 0.0) + w / z
    found = Program.from_string(program.text()).map(knowledge=knowledge)
    assert list(found.queries) == program.queries
    assert found.probability == pytest.approx(max(joint.values()), abs=1e-9)
    assert joint[tuple(found.queries.values())] == pytest.approx(found.probability, abs=1e-9)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_programs(), st.data())
def test_dt_finds_the_strategy_of_greatest_expected_utility(program: RandomProgram,
                                                            data: st.DataObject) -> None:
    decisions = data.draw(st.lists(st.sampled_from(list(program.facts)), min_size=1,
                                   unique=True))
    atoms = sorted({head for head, _ in program.rules} | set(program.facts))
    utilities = data.draw(st.lists(st.tuples(st.sampled_from(atoms), st.booleans(),
                                             st.sampled_from([-10.0, -3.0, -1.0, 2.0, 5.0])),
                                   min_size=1, max_size=4, unique_by=lambda u: u[:2]))
    text = program.text()
    for fact in decisions:
        text = text.replace(f"{program.facts[fact]}::{fact}.", f"?::{fact}.", 1)
    text += "".join(f"utility({a if positive else NOT + a}, {u}).\n"
                    for a, positive, u in utilities)

    def expected(strategy: dict[str, bool]) -> float:
        fixed = RandomProgram({f: (1.0 if strategy[f] else 0.0) if f in strategy else p
                               for f, p in program.facts.items()}, program.ad, program.rules,
                              [], program.evidence)
        worlds = [(w, m) for w, m in fixed.worlds() if fixed.consistent(m)]
        z = sum(w for w, _ in worlds)
        if z == 0:
            return -math.inf
        return sum(u * sum(w for w, m in worlds if (a in m) == positive) / z
                   for a, positive, u in utilities)

    strategies = [dict(zip(decisions, values, strict=True))
                  for values in itertools.product([False, True], repeat=len(decisions))]
    best = max(expected(s) for s in strategies)
    assume(best > -math.inf)
    found = Program.from_string(text).decide()
    assert set(found.decisions) == set(decisions)
    assert found.utility == pytest.approx(best, abs=1e-9)
    assert expected(found.decisions) == pytest.approx(best, abs=1e-9)


def test_samples_are_repeatable_with_a_seed_and_exact_under_rare_evidence() -> None:
    # P(e) = 0.01 ** 30 = 1e-60: rejection sampling would never see it.
    facts = " ".join(f"0.01::f{i}." for i in range(30))
    body = ", ".join(f"f{i}" for i in range(30))
    p = Program.from_string(f"{facts} 0.3::g. e :- {body}. q :- e, g. evidence(e, true). "
                            "query(q). query(f5).")
    first, again = p.sample(500, seed=3), p.sample(500, seed=3)
    assert [s.queries for s in first] == [s.queries for s in again]
    assert all(s.queries["f5"] for s in first)
    assert sum(s.queries["q"] for s in first) / 500 == pytest.approx(0.3, abs=0.07)


# A query whose atom has one body and one user: compiling for the evidence
# alone must keep its definition, or its value in every world reads false.
# P(a0 | a2) = P(f1) and the MPE world with a2 has f0 and f1 (0.1 x 0.9 > 0.1 x 0.1).
SPLICEABLE_QUERY = ("0.1::f0. 0.9::f1. a0 :- f0, f1. a2 :- f0. a2 :- a0. "
                    "query(a0). evidence(a2, true).")


@pytest.mark.parametrize("knowledge", ["bdd", "ddnnf"])
def test_a_query_with_one_body_and_one_user_keeps_its_value(knowledge: str) -> None:
    program = Program.from_string(SPLICEABLE_QUERY)
    explanation = program.mpe(knowledge=knowledge)
    assert explanation.queries == {"a0": True}
    assert explanation.probability == pytest.approx(0.09)
    samples = program.sample(2000, seed=3, knowledge=knowledge)
    share = sum(s.queries["a0"] for s in samples) / 2000
    assert share == pytest.approx(0.9, abs=5 * math.sqrt(0.9 * 0.1 / 2000))


def test_mpe_of_an_annotated_disjunction_counts_it_once() -> None:
    p = Program.from_string("0.2::a; 0.5::b. 0.3::r. w :- r. w :- a. evidence(w, true). "
                            "query(a). query(r). query(b).")
    # Worlds with w: r and b (0.3 * 0.5), r and no head (0.09), a without r (0.2 * 0.7).
    explanation = p.mpe()
    assert explanation.queries == {"a": False, "r": True, "b": True}
    assert explanation.probability == pytest.approx(0.15)


def test_the_instances_of_one_probabilistic_rule_have_distinct_names_in_proofs() -> None:
    # Both instances (X = 1, X = 2) are labelled by their head; a proof read
    # "h, \\+h" (found by benchmarks/compare_tasks.py).  P(h) = 1 - 0.5 * 0.5.
    found = Program.from_string("b(1). b(2). 0.5::h :- b(X). query(h).").explain()
    proofs = [(p.literals, p.probability) for p in found.proofs["h"]]
    first, second = "'$choice'(h)#1", "'$choice'(h)#2"
    assert proofs == [([(second, True)], 0.5), ([(first, True), (second, False)], 0.25)]


def test_an_ad_head_no_atom_uses_is_part_of_none_in_mpe() -> None:
    # "c :- a, fail." only makes grounding reach the head a; it changed the MPE
    # from 0.35 (not b: 0.7, then not c: 0.5) to 0.3 (a: 0.6, not c: 0.5), as
    # if a and "none" were told apart (found by benchmarks/compare_tasks.py).
    for extra in ("", "c :- a, fail."):
        p = Program.from_string(f"0.6::a; 0.3::b. 0.5::c :- b. {extra} query(c).")
        assert p.mpe(evidence={"b": False}).probability == pytest.approx(0.7 * 0.5)
        assert p.mpe(evidence={"b": True}).probability == pytest.approx(0.3 * 0.5)


def test_mpe_below_the_smallest_float_is_printed_from_its_log() -> None:
    facts = " ".join(f"0.1::f{i}." for i in range(400))
    body = ", ".join(f"f{i}" for i in range(400))
    explanation = Program.from_string(f"{facts} e :- {body}. evidence(e, true).").mpe()
    assert explanation.to_text().endswith("% Probability: 1e-400\n")
    assert len(explanation.choices) == 400


MPE_PROGRAM = """\
0.3::x. 0.6::y. 0.5::u.
z :- x. z :- y.
query(x). query(z). query(y). query(u).
"""


def test_mpe_cli_prints_as_problog(tmp_path) -> None:
    result = doorlog(tmp_path, "mpe", write(tmp_path, MPE_PROGRAM))
    assert result.returncode == 0, result.stderr
    # 0.7 * 0.6 * 0.5; u's tie goes to true, as problog mpe answers it.
    assert result.stdout == "\\+x\nz\ny\nu\n% Probability: 0.21\n"
    result = doorlog(tmp_path, "mpe", "--format", "json", "mpe.pl", "-o", "out.json")
    assert result.returncode == 1 and "mpe.pl" in result.stderr
    assert not (tmp_path / "out.json").exists()


def test_mpe_cli_reports_inconsistent_evidence_in_one_line(tmp_path) -> None:
    name = write(tmp_path, "0.3::x. evidence(x, true). evidence(x, false).")
    result = doorlog(tmp_path, "mpe", name)
    assert result.returncode == 1
    assert result.stderr.startswith("InconsistentEvidenceError:")
    assert len(result.stderr.strip().splitlines()) == 1


def test_sample_cli_text_and_json(tmp_path) -> None:
    name = write(tmp_path, "0.4::x. 1.0::y. z :- x, y. evidence(z, true). query(x). query(y).")
    result = doorlog(tmp_path, "sample", name, "-N", "3", "--seed", "5", "--with-probability")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "\n----------------\n".join(["x.\ny.\n% Probability: 0.4"] * 3) + "\n"
    result = doorlog(tmp_path, "sample", name, "-N", "2", "--format", "json", "-o", "s.json")
    assert result.returncode == 0, result.stderr
    rows = json.loads((tmp_path / "s.json").read_text())
    assert rows == [{"queries": {"x": True, "y": True}}] * 2


def test_explain_cli_prints_proofs_then_probabilities(tmp_path) -> None:
    name = write(tmp_path, "0.3::x. 0.6::y. 0.2::w. z :- x. z :- y, \\+w. query(z).")
    result = doorlog(tmp_path, "explain", name)
    assert result.returncode == 0, result.stderr
    # z = x or (y and not w); which disjoint terms depends on the variable order.
    head, proofs = result.stdout.split("\n\n\n")
    assert proofs == "Probabilities\n-------------\nz:\t0.636     \n"
    assert head.startswith("Proofs\n------\n")
    lines = head.splitlines()[2:]
    chances = [float(re.fullmatch(r"z :- .+\.  % P=(\S+)", line)[1]) for line in lines]
    assert sum(chances) == pytest.approx(0.636, abs=1e-7) and len(chances) >= 2
    result = doorlog(tmp_path, "explain", name, "--max-proofs", "1", "--format", "json")
    (proof,) = json.loads(result.stdout)["z"]["proofs"]
    assert proof["probability"] == pytest.approx(max(chances), abs=1e-7)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_programs())
def test_the_ground_program_has_the_programs_probabilities(program: RandomProgram) -> None:
    worlds = [(w, m) for w, m in program.worlds() if program.consistent(m)]
    assume(sum(w for w, _ in worlds) > 0)
    ground = Program.from_string(program.text()).ground()
    again = Program.from_string(ground.to_pl()).query()
    assert again == pytest.approx(program.conditional(), abs=1e-9)
    graph = ground.to_networkx()
    assert set(graph.nodes) == set(ground.nodes)
    assert {graph.nodes[n]["label"] for n in graph} <= set(ground.names().values())


def test_a_probabilistic_rule_with_a_disjunction_reads_back_as_one_choice() -> None:
    # Each instance (X = 1, 2) is one choice over both bodies of its
    # disjunction; printed as two clauses per instance it read back as four
    # choices, and the second body's choice as the head itself ("h :- r, h.";
    # found by benchmarks/compare_tasks.py).  By hand, given r: 1 - 0.4 ** 2;
    # given not r: 1 - (1 - 0.6 * 0.3) * (1 - 0.6 * 0.4).
    text = "b(1). b(2). 0.3::q(1). 0.4::q(2). 0.2::r. 0.6::h :- b(X), (q(X) ; r). query(h)."
    expected = 0.2 * (1 - 0.4 ** 2) + 0.8 * (1 - 0.82 * 0.76)
    ground = Program.from_string(text).ground().to_pl()
    assert Program.from_string(ground).query() == pytest.approx({"h": expected})
    assert "h :- r, h." not in ground


def test_ground_cli_formats(tmp_path) -> None:
    name = write(tmp_path, "0.3::x. 0.6::y. 0.4::z :- x. w :- z, \\+y. q :- fail.\n"
                 "query(w). query(q). evidence(x).")
    result = doorlog(tmp_path, "ground", name)
    assert result.returncode == 0, result.stderr
    # In grounding order, which puts z (reached through w) before y.
    assert sorted(result.stdout.splitlines()) == sorted([
        "0.3::x.", "0.6::y.", "0.4::z :- x.", "w :- z, \\+y.", "q :- fail.", "query(w).",
        "query(q).", "evidence(x)."])
    cnf = doorlog(tmp_path, "ground", name, "--format", "cnf").stdout.splitlines()
    header = next(line for line in cnf if line.startswith("p cnf"))
    clauses = [line for line in cnf if not line.startswith(("c", "p"))]
    assert int(header.split()[3]) == len(clauses) and all(c.endswith(" 0") for c in clauses)
    assert "c query w" in "\n".join(cnf)
    dot = doorlog(tmp_path, "ground", name, "--format", "dot").stdout
    assert dot.startswith("digraph") and 'label="x\\n0.3"' in dot
    data = json.loads(doorlog(tmp_path, "ground", name, "--format", "json").stdout)
    assert {c["name"]: c["probability"] for c in data["choices"]} == {"x": 0.3, "y": 0.6, "z": 0.4}
    assert data["queries"]["q"] is None


def test_a_circuit_as_a_networkx_graph_has_its_roots_and_literals() -> None:
    from doorlog.kc.circuit import compile
    from doorlog.kc.formula import Formula

    f = Formula()
    for p in (0.3, 0.6):
        var = f.add_variable((1 - p, p), f"x{var_count(f)}")
        f.variable_of[var + 1] = var
    f.definitions[3] = [(1,), (2,)]
    f.roots["or"] = (3,)
    graph = compile(f).to_networkx()
    (root,) = [n for n in graph if "roots" in graph.nodes[n]]
    assert graph.nodes[root]["roots"] == ["or"]
    labels = {graph.nodes[n]["label"] for n in graph if graph.nodes[n]["kind"] == "literal"}
    assert labels == {"x0", "x1"}


def var_count(f) -> int:
    return f.variable_count


def test_map_cli_prints_each_query_with_0_or_1(tmp_path) -> None:
    # P(x, y | z): (0, 1) = 0.42 / 0.72 beats (1, 0) = 0.12 / 0.72 and (1, 1) = 0.18 / 0.72.
    name = write(tmp_path, "0.3::x. 0.6::y. z :- x. z :- y. evidence(z). query(x). query(y).")
    result = doorlog(tmp_path, "map", name)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "x:\t0\ny:\t1\n% Probability: 0.5833333333\n"


def test_dt_cli_prints_decisions_and_score_as_problog(tmp_path) -> None:
    # Umbrella: -2 for sure; none: -10 * 0.3 = -3 when it rains; a hat is worth it (-1 without).
    name = write(tmp_path, "0.3::rain. ?::umbrella. ?::hat. wet :- rain, \\+umbrella.\n"
                 "utility(wet, -10). utility(umbrella, -2). utility(\\+hat, -1).")
    result = doorlog(tmp_path, "dt", name)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "     hat:\t1 \numbrella:\t1 \nSCORE: -2.0\n"


def test_a_decision_outside_dt_is_an_unknown_function_as_in_problog() -> None:
    from doorlog import DoorlogError

    with pytest.raises(DoorlogError, match="Unknown function '\\?'/0"):
        Program.from_string("?::d. a :- d. query(a).").query()
