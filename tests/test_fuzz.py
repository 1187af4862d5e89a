"""The fuzzing harness (tools/fuzz) in CI.

- The harness itself: the enumerator's answers are worked out by hand here,
  delta debugging finds a minimal failing subset, the watchdog catches a step
  that overruns, and each oracle fails on a planted fault.
- A small fixed-seed campaign: generated, mutated and pathological programs
  through oracles 1-4 (ProbLog, oracle 5, is never run by a test), and door,
  LFI and API cases.  Every failure must be one of the still-open bugs
  (recognised from the failure and its input, not its symptom alone), and
  every construct of the generator must be used (so the campaign cannot
  quietly shrink to nothing).
- The bugs the harness found (tools/fuzz/BUGS.md, ``B<n>``): each fixed
  one pinned by its reproducer with the value worked out by hand, each open
  one a strict xfail naming its id, which passes loudly once it is fixed --
  but B26, a slowness within a factor of two of ProbLog's, for which a time
  budget would pass or fail with the machine's load.
"""

from __future__ import annotations

import random
import re

import pytest

from tools.fuzz import oracles
from tools.fuzz.campaign import ProgramChecker, Settings, run_programs
from tools.fuzz.cases import Case, run_case, run_cases
from tools.fuzz.generate import generate
from tools.fuzz.model import (
    Atom,
    Clause,
    Evidence,
    Findall,
    Length,
    Neg,
    Pos,
    Prob,
    ProgramModel,
    Var,
)
from tools.fuzz.problog import ProblogRun
from tools.fuzz.record import Recorder
from tools.fuzz.render import render
from tools.fuzz.runner import Worker
from tools.fuzz.shrink import Budget, ddmin
from tools.fuzz.worlds import Expected, Unsupported, expected_answers

X, Y, Z = Var("X"), Var("Y"), Var("Z")


def fact(pred, *args, p=None):
    return Clause(((None if p is None else Prob(p, str(p)), Atom(pred, args)),))


def rule(head, *body, p=None):
    return Clause(((None if p is None else Prob(p, str(p)), head),), tuple(body))


def answers(model):
    return expected_answers(model).answers


# --- the enumerator, by hand ----------------------------------------------------------


def test_a_probabilistic_rule_draws_once_per_body_substitution():
    # ProbLog: 0.5::h :- b(X). with b(1), b(2) is 1 - 0.5^2, not 0.5.
    model = ProgramModel([fact("b", 1), fact("b", 2), rule(Atom("h"), Pos(Atom("b", (X,))),
                                                           p=0.5)], [Atom("h")])
    assert answers(model) == {"h": pytest.approx(0.75, abs=1e-12)}


def test_annotated_disjunction_heads_exclude_each_other():
    ad = Clause(((Prob(0.3, "0.3"), Atom("c", (1,))), (Prob(0.5, "0.5"), Atom("c", (2,)))))
    model = ProgramModel([ad, rule(Atom("q"), Pos(Atom("c", (1,))), Neg(Atom("c", (2,))))],
                         [Atom("q"), Atom("c", (X,))])
    found = answers(model)
    assert found["q"] == pytest.approx(0.3, abs=1e-12)          # c(1) excludes c(2)
    assert found["c(2)"] == pytest.approx(0.5, abs=1e-12)


def test_positive_cycles_take_the_least_model_of_each_world():
    edges = [fact("e", 1, 2, p=0.5), fact("e", 2, 1, p=0.5), fact("e", 2, 3, p=0.5)]
    path = [rule(Atom("p", (X, Y)), Pos(Atom("e", (X, Y)))),
            rule(Atom("p", (X, Y)), Pos(Atom("e", (X, Z))), Pos(Atom("p", (Z, Y))))]
    model = ProgramModel(edges + path, [Atom("p", (1, 3)), Atom("p", (1, 1)),
                                        Atom("p", (3, 1))])
    assert answers(model) == {"p(1,3)": pytest.approx(0.25), "p(1,1)": pytest.approx(0.25),
                              "p(3,1)": 0.0}


def test_findall_lists_the_answers_of_each_world():
    model = ProgramModel([fact("g", 1, p=0.5), fact("g", 2, p=0.5),
                          rule(Atom("n", (Y,)), Findall(X, Atom("g", (X,)), Z),
                               Length(Z, Y))], [Atom("n", (Y,))])
    assert answers(model) == {"n(0)": 0.25, "n(1)": 0.5, "n(2)": 0.25}


def test_evidence_conditions_and_zero_evidence_is_inconsistent():
    program = [fact("a", p=0.4), fact("c", p=0.3), rule(Atom("b"), Pos(Atom("a"))),
               rule(Atom("b"), Neg(Atom("c")))]
    model = ProgramModel(program, [Atom("a"), Atom("b")], [Evidence(Atom("b"), True)])
    # P(b) = 1 - P(not a and c) = 0.82; P(a | b) = 0.4 / 0.82.
    assert answers(model) == {"a": pytest.approx(0.4 / 0.82), "b": pytest.approx(1.0)}
    impossible = ProgramModel(program, [Atom("a")], [Evidence(Atom("b"), False),
                                                     Evidence(Atom("a"), True)])
    assert expected_answers(impossible).inconsistent


def test_the_enumerator_refuses_what_it_cannot_decide():
    loop = ProgramModel([rule(Atom("p"), Neg(Atom("q"))), rule(Atom("q"), Neg(Atom("p")))],
                        [Atom("p")])
    with pytest.raises(Unsupported, match="stratified"):
        expected_answers(loop)
    undefined = ProgramModel([rule(Atom("p"), Pos(Atom("r")))], [Atom("p")])
    with pytest.raises(Unsupported, match="undefined"):
        expected_answers(undefined)


def test_generation_is_deterministic_in_the_seed():
    assert render(generate(random.Random("s:1"))) == render(generate(random.Random("s:1")))
    assert render(generate(random.Random("s:1"))) != render(generate(random.Random("s:2")))


# --- shrinking, the watchdog, the oracles ----------------------------------------------


def test_ddmin_finds_a_minimal_failing_subset():
    items = list(range(40))
    found = ddmin(items, lambda xs: 7 in xs and 31 in xs, Budget(500, 60))
    assert found == [7, 31]


def test_the_watchdog_reports_a_hang_and_restarts_the_worker():
    with Worker() as worker:
        assert worker.call({"kind": "sleep", "seconds": 30}, 1.0) == {"hang": 1.0}
        reply = worker.call({"kind": "api", "text": "0.25::a. query(a)."}, 30)
        assert reply["answers"] == {"a": 0.25} and worker.restarts == 1


@pytest.mark.parametrize("problog, hard", [
    ("sleep 30", True),                                                 # no answer in time
    ("echo 'An unexpected error has occurred.'; exit 1", True),         # its own crash
    ("echo 'NonGroundProbabilisticClause: at 1:1.'; exit 1", False),    # an error: an answer
    ("exit 0", False),                                                  # answers (none)
])
def test_a_hang_problog_cannot_answer_either_is_counted_not_failed(tmp_path, problog, hard):
    command = tmp_path / "problog"
    command.write_text(f"#!/bin/sh\n{problog}\n")
    command.chmod(0o755)
    settings = Settings(n=2, seed="hard", budget=0.001, cli_every=0, process_every=0,
                        mix=(0.0, 0.0), shrink=False, problog=str(command),
                        hang_check_timeout=0.5)
    recorder = Recorder(tmp_path / "out")
    counts = run_programs(settings, recorder)
    kept = sorted(p.name for p in (tmp_path / "out").glob("hard/*.pl"))
    if hard:
        assert counts["hangs ProbLog cannot answer either"] == 2 and recorder.count == 0
        assert kept == ["000000.pl", "000001.pl"]
    else:
        assert recorder.by_oracle["hang"] >= 2 and not kept


def test_the_oracles_fail_on_planted_faults():
    model = ProgramModel([fact("a", p=0.4)], [Atom("a")])
    expected = expected_answers(model)
    wrong = {"answers": {"a": 0.4 + 2e-9}}
    assert oracles.enumeration("api-bdd", expected, wrong)[0].kind == "differ"
    assert oracles.enumeration("api-bdd", expected, {"answers": {"a": 0.4}}) == []
    assert oracles.compilers({"answers": {"a": 0.4}}, wrong)[0].oracle == "compilers"
    escaped = {"error": "KeyError", "message": "'x'", "doorlog": False, "traceback": ""}
    assert oracles.no_escape("api-bdd", escaped)[0].oracle == "traceback"
    two_lines = {"code": 1, "stderr": "ParseError: bad at 1:2.\nmore\n"}
    assert oracles.cli_contract("cli", two_lines)[0].kind == "stderr"
    caret = {"code": 1, "stderr": "ParseError: bad at 1:2.\na b\n  ^\n"}
    assert oracles.cli_contract("cli", caret) == []
    assert oracles.cli_contract("cli", {"code": 2, "stderr": "Interna"})[0].kind == "exit 2"
    assert oracles.roundtrip({"parsed": True, "same": False, "detail": "x"})[0].oracle == \
        "roundtrip"


def test_the_problog_oracle_fails_on_planted_faults():
    ours = {"answers": {"a": 0.4, "b(1)": 0.0}}
    assert oracles.problog(ProblogRun({"a": 0.4}), ours) == []      # an answer left out is 0
    assert oracles.problog(ProblogRun({"a": 0.4 + 2e-9}), ours)[0].kind == "differ"
    assert oracles.problog(ProblogRun({"a": 0.4, "c": 0.5}), ours)[0].kind == "differ"
    inconsistent = ProblogRun(None, "InconsistentEvidenceError: ...")
    ours_inconsistent = {"error": "InconsistentEvidenceError", "message": "", "doorlog": True}
    assert oracles.problog(inconsistent, ours_inconsistent) == []
    assert oracles.problog(inconsistent, ours)[0].kind == "outcome"
    assert oracles.problog(ProblogRun({"a": 0.4}), ours_inconsistent)[0].kind == \
        "InconsistentEvidenceError"
    assert oracles.problog(ProblogRun(None, "timeout"), ours) == []


def test_problog_failing_on_a_program_the_enumeration_answers_is_known_not_failed():
    rejected = ProblogRun(None, "NegativeCycle: Negative cycle detected at 21:15.")
    crashed = ProblogRun(None, "AssertionError", crashed=True)
    answered = Expected(inconsistent=False, answers={"f7": 0.0}, per_query=[{"f7": 0.0}],
                        worlds=1728, choices=9)
    assert oracles.known_problog_failure(rejected, answered)
    assert oracles.known_problog_failure(crashed, answered)
    assert not oracles.known_problog_failure(rejected, None)    # no reference: a failure
    assert oracles.problog(rejected, {"answers": {"f7": 0.0}})[0].kind == "outcome"
    assert not oracles.known_problog_failure(ProblogRun(None, "UnknownClause: x"), answered)
    assert not oracles.known_problog_failure(ProblogRun({"f7": 0.0}), answered)


# --- the fixed-seed campaign ----------------------------------------------------------

CI = Settings(n=100, seed="ci-1", budget=5.0, cli_every=2, process_every=50, shrink=False,
              pathological_size=2000)
"""Small for CI: a hang costs a whole budget, so the pathological programs stay small."""
CONSTRUCTS = [
    "fact", "rule", "probabilistic fact", "non-ground probabilistic fact",
    "probabilistic rule", "annotated disjunction", "annotated disjunction with body",
    "probability expression", "Pos", "Neg", "not/1", "Compare", "Is", "Unify", "Between",
    "Member", "Findall", "Length", "SumList", "Disjunction", "direct recursion",
    "mutual recursion", "library(lists)", "ground query", "open query", "evidence pair",
    "evidence single", "evidence neg"]


def unexplained(recorder: Recorder) -> list[dict]:
    """Every failure of a CI run, with its input.  None is explained away: a fixed
    bug of tools/fuzz/BUGS.md that comes back fails the CI (the one open bug, B26,
    needs a 20,000-deep list, far beyond the CI's small programs)."""
    return [failure.to_dict() | where | {"input": text[:300]}
            for failure, where, text in recorder.kept]


@pytest.fixture(scope="module")
def campaign():
    recorder = Recorder(None, keep_inputs=True)
    counts = run_programs(CI, recorder)
    return counts, recorder


def test_the_ci_campaign_finds_only_known_bugs(campaign):
    _, recorder = campaign
    assert unexplained(recorder) == []


def test_the_ci_campaign_exercises_everything(campaign):
    counts, _ = campaign
    missing = [c for c in CONSTRUCTS if counts[f"construct: {c}"] < 2]
    assert not missing
    assert counts["enumerated"] >= 40 and counts["inconsistent evidence"] >= 3
    assert counts["mutated"] >= 40 and counts["pathological"] >= 1
    assert 0 < counts["parsed"] - counts["generated"] < counts["mutated"]   # mutants both ways
    assert counts["runs: cli"] >= 45 and counts["runs: cli-process"] >= 2


def test_shards_split_one_seed_between_parallel_runs():
    quick = Settings(n=5, seed="ci-1", budget=5.0, cli_every=0, process_every=0,
                     shrink=False, problog=None)
    counts = [run_programs(Settings(**{**quick.__dict__, "shard": (k, 2)}), Recorder(None))
              for k in (0, 1)]
    whole = run_programs(quick, Recorder(None))
    assert [c["programs"] for c in counts] == [3, 2]   # indices 0, 2, 4 and 1, 3
    for key in ("generated", "mutated", "pathological", "enumerated", "parsed"):
        assert counts[0][key] + counts[1][key] == whole[key], key
    # every k-th step by place in the shard: the odd shard gets its CLI runs too
    cli = Settings(**{**quick.__dict__, "cli_every": 2, "shard": (1, 2)})
    assert run_programs(cli, Recorder(None))["runs: cli"] == 1   # indices 1 and 3


@pytest.mark.parametrize("kind,n", [("door", 5), ("lfi", 20), ("api", 30)])
def test_door_lfi_and_api_cases_find_only_known_bugs(kind, n):
    recorder = Recorder(None, keep_inputs=True)
    counts = run_cases(kind, n, Settings(seed="ci-1", budget=10.0, process_every=0,
                                         shrink=False), recorder)
    assert counts["cases"] == n
    assert unexplained(recorder) == []


# --- the bugs of tools/fuzz/BUGS.md: fixed ones pinned, open ones strict xfails ------

API_PROGRAM = "0.4::a. 0.3::c. b :- a. b :- \\+ c. query(b).\n"
"""P(b) = 1 - P(not a, c) = 1 - 0.6 * 0.3 = 0.82; given not a, P(b) = P(not c) = 0.7."""
ALL_RUNS = ("roundtrip", "api-bdd", "api-ddnnf", "cli")
LARGE_RUNS = ("api-bdd", "cli")
"""For the large reproducers, whose bugs were in the grounding both compilers share."""


def test_every_bug_the_tests_cite_is_in_the_catalogue():
    """tools/fuzz/BUGS.md is the one catalogue the ``B<n>`` ids point at (it ships
    with the repository), and the reproducer files it links exist."""
    from pathlib import Path

    folder = Path(__file__).resolve().parent.parent / "tools" / "fuzz"
    catalogue = (folder / "BUGS.md").read_text(encoding="utf-8")
    cited = set(re.findall(r"\bB(\d+)\b", Path(__file__).read_text(encoding="utf-8")))
    described = set(re.findall(r"^## B(\d+)\. ", catalogue, re.MULTILINE))
    assert cited and cited <= described
    assert described == {str(n) for n in range(1, len(described) + 1)}
    linked = re.findall(r"\]\((bugs/[^)]+)\)", catalogue)
    assert linked and all((folder / name).is_file() for name in linked)


def test_a_formula_the_ddnnf_finds_hard_is_answered_within_the_budget():
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "tools" / "fuzz" / "bugs"
            / "B25-s8-43476.pl").read_text(encoding="utf-8")
    with Worker() as worker:   # about 2 s on an idle machine
        checker = ProgramChecker(worker, Settings(budget=15.0))
        replies = checker.run(text, ("api-ddnnf",))
    assert checker.judge(replies, expect({"d5(3,3)": 0.0028446417271766216})) == []


def deep_negation(n: int) -> str:
    return "0.3::a.\nq :- " + "\\+ " * n + "a.\nquery(q).\n"


def wide_disjunction(n: int) -> str:
    return ("g :- " + " ; ".join(f"x({i})" for i in range(n)) + ".\n"
            f"0.5::x(1).\n0.5::x({n - 1}).\nquery(g).\n")


def rule_chain(n: int) -> str:
    return "".join(f"p{i} :- p{i + 1}.\n" for i in range(n)) + f"0.5::p{n}.\nquery(p0).\n"


def long_conjunction(n: int) -> str:
    return "q :- " + ", ".join(f"X{i} = {i}" for i in range(n)) + ".\nquery(q).\n"


def member_list(n: int) -> str:
    return (":- use_module(library(lists)).\n0.5::l([" + ",".join(map(str, range(n)))
            + f"]).\nq :- l(L), member(X, L), X > {n - 2}.\nquery(q).\n")


def expect(answers: dict[str, float]) -> Expected:
    return Expected(False, answers, [answers], 0, 0)


FIXED_ANSWERS = [   # the values by hand: an odd number of negations of a, one of two x's ...
    pytest.param(deep_negation(3001), {"q": 0.7}, ALL_RUNS, id="B2-deep-negation"),
    pytest.param(wide_disjunction(5000), {"g": 0.75}, LARGE_RUNS, id="B3-wide-disjunction"),
    pytest.param("a('x\\q\ny').\nquery(a(X)).\n", {"a('x\\\\q\\ny')": 1.0}, ALL_RUNS,
                 id="B6-undefined-escape-kept"),
    pytest.param(":- use_module(library(lists)).\nq(S) :- numlist(1, 10000, L), "
                 "sum_list(L, S).\nquery(q(S)).\n", {"q(50005000)": 1.0},  # 10000 * 10001 / 2
                 LARGE_RUNS, id="B7-numlist-sum-10000"),
    pytest.param(rule_chain(3000), {"p0": 0.5}, LARGE_RUNS, id="B15-rule-chain"),
    pytest.param(long_conjunction(100_000), {"q": 1.0}, ("roundtrip", "api-bdd"),
                 id="B21-long-conjunction-prints"),
    pytest.param(member_list(2000), {"q": 0.5}, LARGE_RUNS, id="B16-member-list"),
    pytest.param("0.3::a(1). 0.5::b(1, 2). 0.2::b(1, 3).\nq :- a(X), " + "\\+ " * 2001
                 + "b(X, Y).\nquery(q).\n", {"q": 0.3 * 0.4}, ALL_RUNS,   # a, and no b(1, _)
                 id="B17-deep-negation-with-variables"),
]


@pytest.fixture(scope="module")
def checker():
    with Worker() as worker:
        # Generous for the fixed bugs (each answers in about a second on an idle
        # machine, and took from 16 s to minutes before); the open ones take minutes.
        yield ProgramChecker(worker, Settings(budget=30.0))


@pytest.mark.parametrize("text,answers,runs", FIXED_ANSWERS)
def test_fixed_program_answers(checker, text, answers, runs):
    assert checker.judge(checker.run(text, runs), expect(answers)) == []


FIXED_ERRORS = [
    pytest.param("a(1e309).\nquery(a(X)).\n", "ParseError", id="B4-float-out-of-range"),
    pytest.param("nat(0).\nnat(s(X)) :- nat(X).\nquery(nat(X)).\n", "GroundingLimitError",
                 id="B5-open-nat"),
    pytest.param(":- use_module(library(" + "a" * 300 + ")).\n", "DoorlogError",
                 id="B14-long-library-name"),
    pytest.param(":- consult('" + "b" * 300 + "').\n", "InvalidFileError",
                 id="B14-long-file-name"),
    pytest.param(":- consult('a\x00b').\n", "InvalidFileError", id="B14-nul-file-name"),
    pytest.param(":- use_module('a\x00b').\n", "InvalidFileError", id="B14-nul-module-name"),
    pytest.param("0.5::a.\nevidence(4, Y5).\nquery(a).\n", "DoorlogError",
                 id="B22-number-evidence-atom"),
]


@pytest.mark.parametrize("text,error", FIXED_ERRORS)
def test_fixed_program_errors(checker, text, error):
    replies = checker.run(text, ("roundtrip", "api-bdd", "cli"))   # refused before compiling
    assert checker.judge(replies, None) == []
    assert replies["api-bdd"]["error"] == error
    assert replies["cli"]["code"] == 1 and replies["cli"]["stderr"].startswith(error + ": ")


B1_PROGRAM = ("d(1). d(2). d(3). d(4).\n0.05::b(X) :- d(X).\n0.25::c(X) :- d(X).\n"
              "0.25::g :- c(X), findall(Y, b(Y), L).\nquery(g).\n")


@pytest.mark.parametrize("runs", [("api-bdd",), ("api-ddnnf",)])
def test_fixed_b1_findall_rule_compiles(runs):
    # ProbLog draws the rule once per (X, L), L the one list findall gives: four X's.
    # A 3 s budget: the BDD's blow-up ran for minutes (tools/fuzz/BUGS.md, B1).
    with Worker() as worker:
        fast = ProgramChecker(worker, Settings(budget=3.0))
        expected = expect({"g": 1 - (1 - 0.25 * 0.25) ** 4})
        assert fast.judge(fast.run(B1_PROGRAM, runs), expected) == []


def api(**step) -> dict:
    return {"kind": "api", "text": API_PROGRAM, "knowledge": "bdd"} | step


FIXED_API_ANSWERS = [
    pytest.param(api(queries=repr("b")), {"b": 0.82}, id="B8-query-string-is-one-query"),
    pytest.param(api(queries=repr(["b"]), evidence=repr({"a": "false"})), {"b": 0.7},
                 id="B9-evidence-false-string"),
    pytest.param(api(queries=repr(["b"]), evidence=repr({"a": "true"})), {"b": 1.0},
                 id="B9-evidence-true-string"),
    pytest.param(api(queries=repr(["b"]), evidence=repr([("a", False)])), {"b": 0.7},
                 id="B10-evidence-pairs"),
]


@pytest.mark.parametrize("step,answers", FIXED_API_ANSWERS)
def test_fixed_api_answers(checker, step, answers):
    reply = checker.worker.call(step, checker.settings.budget)
    assert reply.get("answers") == pytest.approx(answers, abs=1e-12), reply


FIXED_API_ERRORS = [
    pytest.param(api(queries=repr("ab")), "UnknownClause", id="B8-query-string-ab"),
    *[pytest.param(api(evidence=repr({"a": value})), "UsageError", id=f"B9-evidence-{value!r}")
      for value in ("yes", 0, 1, 1.0, None, "False")],
    *[pytest.param(api(queries=repr(value)), "UsageError", id=f"B10-query-{value!r}")
      for value in ([1], [None], [True], [[]], 1)],
    *[pytest.param(api(evidence=repr(value)), "UsageError", id=f"B10-evidence-{value!r}")
      for value in ({1: True}, {None: True}, "a")],
    pytest.param(api(text="a. query(a).", knowledge="sdd"), "UsageError",
                 id="B11-knowledge-unchecked"),
]


@pytest.mark.parametrize("step,error", FIXED_API_ERRORS)
def test_fixed_api_errors(checker, step, error):
    reply = checker.worker.call(step, checker.settings.budget)
    assert reply.get("error") == error and reply["doorlog"], reply


LEARN_FILES = {"m.pl": {"text": "t(_)::a.\n"}, "e.ev": {"text": "evidence(a, true).\n"}}


@pytest.mark.parametrize("option,value", [("--max-iter", "-1"), ("--min-improvement", "nan")],
                         ids=["B13-max-iter", "B13-min-improvement"])
def test_fixed_learn_options_are_refused(checker, option, value):
    step = {"kind": "cli", "argv": ["learn", "m.pl", "e.ev", option, value],
            "files": LEARN_FILES}
    case = Case("lfi", step, expect_error=f"{option} {value}")
    assert run_case(checker.worker, case, checker.settings) == []
    assert checker.worker.call(step, checker.settings.budget)["code"] == 2   # a usage error


def test_fixed_b12_door_box_of_near_zero_size(checker):
    from tools.fuzz.door_cases import DoorCases

    argv = ["predict", "model.pl", "--door", "0", "0", "1e-300", "1e-300", "--handle", "0",
            "0", "1e-300", "1e-300"]
    step = {"kind": "cli", "argv": argv, "files": {"model.pl": {"text":
                                                                DoorCases().learnt_model()}}}
    assert run_case(checker.worker, Case("door-predict", step), checker.settings) == []
    assert checker.worker.call(step, checker.settings.budget)["stderr"].startswith("BadBox: ")


def test_fixed_b19_an_astronomical_number_of_splits_is_refused(checker):
    step = {"kind": "cli", "argv": ["experiment", "--splits", "99999999999999999999",
                                    "--quiet"], "files": {}}
    fast = Settings(budget=3.0)
    assert run_case(checker.worker, Case("door-experiment", step, expect_error="1e20 splits"),
                    fast) == []
