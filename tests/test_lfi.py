"""Learning from interpretations: closed forms, ProbLog's results, EM's monotonicity."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest
from conftest import shared_dir
from hypothesis import given, settings
from hypothesis import strategies as st

from doorlog import DoorlogError, InconsistentEvidenceError, Program
from doorlog.lfi import Example, Skipped, learn, parse_examples
from doorlog.parser import parse_term

COINS = """\
t(_)::heads(C) :- coin(C).
coin(c1). coin(c2).
"""


def test_fully_observed_facts_get_relative_frequencies_in_one_step():
    examples = [{"heads(c1)": True, "heads(c2)": False}, {"heads(c1)": True},
                {"heads(c1)": False, "heads(c2)": True}, {"heads(c2)": False}]
    result = learn(Program.from_string(COINS), examples, max_iter=1)
    # one parameter shared by both coins: 3 heads out of 6 observed tosses
    assert result.weights == pytest.approx({"heads(C) :- coin(C)": 0.5}, abs=1e-12)
    assert result.iterations == 1


def test_rule_parameters_count_only_examples_where_the_body_holds():
    model = Program.from_string("""
        t(_)::push; t(_)::pull.
        t(0.5)::heavy :- push.
        t(0.5)::heavy :- pull.
    """)
    examples = ([{"push": True, "pull": False, "heavy": True}] * 3
                + [{"push": True, "pull": False, "heavy": False}]
                + [{"push": False, "pull": True, "heavy": False}] * 4)
    result = learn(model, examples, max_iter=1)
    weights = list(result.weights.values())
    assert weights == pytest.approx([0.5, 0.5, 0.75, 0.0], abs=1e-12)


def test_annotated_disjunction_heads_stay_normalised():
    model = Program.from_string("t(_)::c(a); t(_)::c(b); t(_)::c(d).")
    examples = ([{"c(a)": True, "c(b)": False, "c(d)": False}] * 3
                + [{"c(a)": False, "c(b)": True, "c(d)": False}] * 2
                + [{"c(a)": False, "c(b)": False, "c(d)": True}])
    result = learn(model, examples)
    assert list(result.weights.values()) == pytest.approx([0.5, 1 / 3, 1 / 6], abs=1e-9)


def test_fixed_heads_keep_their_mass():
    model = Program.from_string("0.4::c(a); t(_)::c(b); t(_)::c(d).")
    examples = [{"c(b)": True}] * 3 + [{"c(d)": True}]
    result = learn(model, examples)
    assert list(result.weights.values()) == pytest.approx([0.45, 0.15], abs=1e-6)


def test_unreached_heads_share_the_none_count():
    # only c(a) is observed: the "none" choice stands for c(b) and c(d)
    model = Program.from_string("t(0.2)::c(a); t(0.3)::c(b); t(0.5)::c(d).")
    result = learn(model, [{"c(a)": True}, {"c(a)": False}, {"c(a)": False},
                           {"c(a)": False}], max_iter=1)
    # c(a): 1 of 4; the other 3 go to c(b) and c(d) in their prior ratio 3:5
    assert list(result.weights.values()) == pytest.approx([0.25, 0.28125, 0.46875], abs=1e-9)


def test_hidden_cause_converges_to_a_stationary_point():
    model = Program.from_string("""
        t(0.3)::cause.
        t(0.6)::effect :- cause.
        0.1::effect :- \\+ cause.
    """)
    examples = [{"effect": True}] * 6 + [{"effect": False}] * 4
    result = learn(model, examples, min_improvement=1e-14)
    p, q = result.weights["cause"], result.weights["effect :- cause"]
    # the marginal of the observed atom matches its frequency at the optimum
    assert p * q + (1 - p) * 0.1 == pytest.approx(0.6, abs=1e-6)
    assert result.log_likelihood == pytest.approx(6 * math.log(0.6) + 4 * math.log(0.4),
                                                  abs=1e-6)


def test_an_example_of_weight_k_counts_as_k_identical_examples():
    model = """
        t(0.3)::cause.
        t(0.6)::effect :- cause.
        0.1::effect :- \\+ cause.
    """
    effect, quiet = (Example(((parse_term("effect"), value),), name) for value, name
                     in ((True, "e"), (False, "q")))
    weighted = learn(Program.from_string(model), [replace(effect, weight=6.0),
                                                  replace(quiet, weight=4.0)])
    copied = learn(Program.from_string(model), [effect] * 6 + [quiet] * 4)
    assert weighted.iterations == copied.iterations
    assert weighted.log_likelihoods == copied.log_likelihoods
    assert weighted.weights == copied.weights


def test_parameter_without_support_keeps_its_value_and_is_reported():
    model = Program.from_string("t(0.3)::a. t(0.7)::b :- c. c :- fail.")
    result = learn(model, [{"a": True}, {"b": False}])
    assert result.weights["b :- c"] == 0.7
    assert result.unsupported == ["b :- c"]


def test_disjunction_whose_body_no_example_reaches_keeps_its_starts():
    # act(l) is excluded by every example through the exactly-one constraint, so
    # the E-step's count for its CPT is rounding noise, which must not be learnt.
    model = """
        t(_)::act(l); t(_)::act(r); t(_)::act(u).
        t(_)::pos(d); t(_)::pos(c) :- act(l).
        t(_)::pos(d); t(_)::pos(c) :- act(r).
        t(_)::pos(d); t(_)::pos(c) :- act(u).
    """
    examples = [{"act(r)": True, "pos(d)": True}, {"act(r)": True, "pos(c)": True},
                {"act(u)": True, "pos(c)": True}, {"act(u)": True, "pos(d)": True},
                {"act(r)": True, "pos(d)": True}]
    start = learn(Program.from_string(model), examples[:1], max_iter=1)
    result = learn(Program.from_string(model), examples, max_iter=50)
    for head in ("pos(d) :- act(l)", "pos(c) :- act(l)"):
        assert result.weights[head] == start.weights[head]
    assert result.weights["pos(d) :- act(r)"] == pytest.approx(2 / 3, abs=1e-9)
    assert result.unsupported == ["pos(c) :- act(l)", "pos(d) :- act(l)"]


def test_impossible_example_is_left_out_and_reported_or_under_strict_an_error():
    model = Program.from_string("t(_)::a. b :- a. c :- fail.")
    examples = [{"a": True}, {"c": True}]
    result = learn(model, examples)
    assert result.skipped == [Skipped("example 2", "c is never true but observed true")]
    assert result.weights["a"] == 1.0
    with pytest.raises(InconsistentEvidenceError, match="Example example 2 is impossible: "
                       "c is never true but observed true"):
        learn(model, examples, strict=True)


def test_example_made_impossible_by_a_fixed_zero_names_the_atom():
    model = Program.from_string("t(_)::a. 0.0::z. b :- a, z.")
    result = learn(model, [{"a": True, "b": True}, {"a": True}])
    assert result.skipped == [Skipped("example 1", "b has probability 0 given a")]
    with pytest.raises(InconsistentEvidenceError, match="example 1 is impossible: b has "
                       "probability 0 given a"):
        learn(model, [{"b": True, "a": True}, {"a": True}], strict=True)


def test_two_observations_of_one_ground_atom_that_disagree_make_an_example_impossible():
    # a :- d. makes a and d one atom: a true with d false has probability 0
    model = Program.from_string("t(_)::d. a :- d. t(0.5)::c. b :- c.")
    result = learn(model, [{"a": True, "d": False}, {"a": True, "b": True}])
    assert [s.example for s in result.skipped] == ["example 1"]
    assert "\\+d contradicts a" in result.skipped[0].reason
    assert result.weights == pytest.approx({"d": 1.0, "c": 1.0}, abs=1e-12)


def test_numpy_booleans_are_truth_values_and_other_values_are_errors():
    import numpy as np

    # a pandas row of a boolean column holds numpy booleans: c true in 3 of 4
    examples = [{"c": np.True_}, {"c": np.bool_(False)}, {"c": np.True_}, {"c": True}]
    assert learn(Program.from_string("t(_)::c."), examples).weights == pytest.approx(
        {"c": 0.75}, abs=1e-9)
    for value in (np.int64(1), 1, 1.0, "true", None):
        with pytest.raises(DoorlogError, match=r"Example 2: the value of c must be True or "
                           r"False, not "):
            learn(Program.from_string("t(_)::c."), [{"c": True}, {"c": value}])


def test_unknown_atom_in_an_example_is_an_error():
    with pytest.raises(DoorlogError, match="No clauses found for 'nope/0'"):
        learn(Program.from_string("t(_)::a."), [{"nope": True}])


def test_unknown_atom_in_an_examples_file_names_the_file_and_line(tmp_path):
    (tmp_path / "ex.ev").write_text("evidence(a, true).\n---\n\n  evidence(nope(1)).\n")
    with pytest.raises(DoorlogError, match=r"No clauses found for 'nope/1' \(observed atom "
                       r"nope\(1\)\) at 4:3 in .*ex\.ev"):
        learn(Program.from_string("t(_)::a."), tmp_path / "ex.ev")


def test_examples_file_errors_name_the_line():
    text = "evidence(a, true).\n---\nevidence(a, maybe).\n"
    with pytest.raises(DoorlogError, match=r"true or false, not maybe at 3:1 in ex\.ev"):
        parse_examples(text, "ex.ev")
    with pytest.raises(DoorlogError, match="ground atom"):
        parse_examples("evidence(p(X), true).", "ex.ev")


def test_examples_file_blocks_and_identical_examples():
    text = "% first\nevidence(a, true).\nevidence(\\+ b).\n---\n\n---\nevidence(a).\n"
    examples = parse_examples(text, "ex.ev")
    assert [e.name for e in examples] == ["ex.ev:2", "ex.ev:7"]
    assert [[(str(a), v) for a, v in e.observations] for e in examples] == [
        [("a", True), ("b", False)], [("a", True)]]


def test_learnt_program_round_trips_through_its_text(tmp_path):
    source = tmp_path / "model.pl"
    source.write_text("% prior\nt(_)::rain.\nt( 0.5 )::wet :- rain.\n0.2::wet.\n",
                      encoding="utf-8")
    examples = [{"rain": True, "wet": True}, {"rain": False, "wet": False},
                {"wet": True}, {"rain": True, "wet": False}]
    result = learn(source, examples)
    assert "t(" not in result.program_text and result.program_text.startswith("% prior\n")
    learnt = tmp_path / "learnt.pl"
    learnt.write_text(result.program_text, encoding="utf-8")
    answers = Program.from_file(learnt).query(["rain", "wet"])
    rain, wet = result.weights["rain"], result.weights["wet :- rain"]
    assert answers["rain"] == pytest.approx(rain, abs=1e-15)
    assert answers["wet"] == pytest.approx(1 - (1 - rain * wet) * 0.8, abs=1e-15)


def test_seed_draws_the_starts_of_unset_parameters():
    model = "t(_)::a. t(_)::b :- a."
    examples = [{"b": True}, {"b": False}, {"b": False}]
    first = learn(Program.from_string(model), examples, max_iter=0, seed=1)
    again = learn(Program.from_string(model), examples, max_iter=0, seed=1)
    other = learn(Program.from_string(model), examples, max_iter=0, seed=2)
    assert first.weights == again.weights != other.weights


# --- ProbLog's reference tasks --------------------------------------------------------

FULLY_OBSERVED = ("coins_full.pl", "action_ad_full.pl", "shared_param_full.pl")


def _tasks():
    folder = shared_dir("lfi")
    return folder, json.loads((folder / "expected.json").read_text())


@pytest.mark.parametrize("task", ["coins_full.pl", "action_ad_full.pl", "shared_param_full.pl",
                                  "alarm_partial.pl", "door_nb_partial.pl"])
@pytest.mark.parametrize("knowledge", ["bdd", "ddnnf"])
def test_reaches_problogs_log_likelihood(task, knowledge):
    folder, expected = _tasks()
    reference = expected[task]
    result = learn(folder / task, folder / reference["examples_file"], knowledge=knowledge)
    assert result.log_likelihood >= reference["log_likelihood"] - 1e-6
    for kept, previous in zip(result.log_likelihoods[1:], result.log_likelihoods, strict=False):
        assert kept >= previous - 1e-9
    if task in FULLY_OBSERVED:
        one_step = learn(folder / task, folder / reference["examples_file"], max_iter=1)
        values = [w["value"] for w in reference["weights"]]
        assert list(one_step.weights.values()) == pytest.approx(values, abs=1e-6)


# --- EM never decreases the likelihood ------------------------------------------------

FACTS = ["f0", "f1", "f2"]
HEADS = ["h0", "h1", "h2"]


@st.composite
def random_task(draw):
    lines = [f"t({draw(st.sampled_from(['_', '0.3', '0.8']))})::{f}." for f in FACTS]
    lines.append("t(_)::g(a); t(_)::g(b); t(_)::g(c).")
    atoms = FACTS + ["g(a)", "g(b)"]
    for i, head in enumerate(HEADS):
        for _ in range(draw(st.integers(1, 2))):
            body = draw(st.lists(st.sampled_from(atoms + HEADS[:i]), min_size=1, max_size=3,
                                 unique=True))
            negated = [f"\\+ {a}" if draw(st.booleans()) else a for a in body]
            prob = draw(st.sampled_from(["", "t(_)::", "0.6::"]))
            lines.append(f"{prob}{head} :- {', '.join(negated)}.")
    observable = FACTS + HEADS + ["g(a)"]
    examples = draw(st.lists(st.dictionaries(st.sampled_from(observable), st.booleans(),
                                             min_size=1, max_size=4), min_size=1, max_size=6))
    return "\n".join(lines), examples, draw(st.integers(0, 5))


@settings(max_examples=40, deadline=None)
@given(random_task())
def test_log_likelihood_never_decreases(task):
    text, examples, seed = task
    result = learn(Program.from_string(text), examples, max_iter=15, seed=seed)
    trace = result.log_likelihoods
    assert all(b >= a - 1e-9 for a, b in zip(trace, trace[1:], strict=False)), trace


def test_learning_again_from_other_examples_reuses_the_circuit():
    model = Program.from_string("t(_)::flip(C) :- side(C). side(s1). side(s2).")
    first = learn(model, [{"flip(s1)": True, "flip(s2)": False}] * 3)
    # the atoms met in the other order: ground in another order, the same structure
    second = learn(model, [{"flip(s2)": True, "flip(s1)": True}, {"flip(s1)": False}])
    assert model.circuits.compilations == 1
    assert first.weights == pytest.approx({"flip(C) :- side(C)": 0.5})
    assert second.weights == pytest.approx({"flip(C) :- side(C)": 2 / 3})


def test_min_improvement_minus_infinity_runs_every_iteration():
    examples = [{"heads(c1)": True}, {"heads(c1)": False}]
    result = learn(Program.from_string(COINS), examples, max_iter=5,
                   min_improvement=-math.inf)
    # fully observed: the first M-step reaches 1/2, the next four keep it
    assert result.iterations == 5 and result.weights["heads(C) :- coin(C)"] == 0.5
