"""ProbLog programs as ProbLog users write them, printed as ProbLog prints them."""

from __future__ import annotations

import pytest
from test_cli import doorlog, write

from doorlog import Program
from doorlog.output import prolog_float


def test_the_tutorial_network_written_with_left_arrows() -> None:
    text = """
    0.1::burglary. 0.2::earthquake.
    0.9::alarm <- burglary, earthquake.
    0.8::alarm <- burglary, \\+earthquake.
    0.1::alarm <- \\+burglary, earthquake.
    calls <- true.
    query(alarm). query(calls).
    """
    alarm = 0.1 * 0.2 * 0.9 + 0.1 * 0.8 * 0.8 + 0.9 * 0.2 * 0.1
    assert Program.from_string(text).query() == pytest.approx({"alarm": alarm, "calls": 1.0})


@pytest.mark.parametrize("term, printed", [
    ("cmp('<')", "cmp('<')"), ("cmp(<)", "cmp(<)"), ("a xor b", "a xor b"),
    ("X div Y", "X1 div X2"), ("scope1:a", "scope1:a"), ("(a|b)", "(a|b)"),
    ("f((a;b))", "f((a; b))"), ("'[]'", "'[]'"), ("[]", "[]"), ("- 1", "-1"), ("-1", "-1"),
    ("-(1)", "-(1)"), ("-(-(1))", "- -(1)"), ("a- -1", "a- -1"), ("1 rdiv 2", "1 rdiv 2"),
    ("f(X, Y, X)", "f(X1,X2,X1)"), ("[A, B|C]", "[X1, X2|X3]"), ("{a, b}", "{a, b}"),
    ("'hello world'", "'hello world'"), ("'it\\'s'", "'it\\'s'"), ("λ", "λ"),
])
def test_answers_print_as_problog_prints_them(term: str, printed: str) -> None:
    """Operators of the reader's own table print in operator form; atoms written in
    quotes keep them; an answer's variables are numbered X1, X2, ... in order."""
    assert Program.from_string(f"p({term}). query(p(_)).").query() == {f"p({printed})": 1.0}


@pytest.mark.parametrize("value, text", [
    (0.9743999999999999, "0.9744"), (0.17999999999999997, "0.18"), (1.0, "1.0"),
    (0.0, "0.0"), (1e-05, "1e-05"), (1 / 3, "0.333333333333333")])
def test_prolog_format_floats_without_float_noise(value: float, text: str) -> None:
    assert prolog_float(value) == text
    assert abs(float(text) - value) < 1e-14


def test_prolog_format_from_the_command_line(tmp_path) -> None:
    result = doorlog(tmp_path, "query", write(tmp_path, "0.96::f. 0.36::g. h :- f ; g. "
                                              "query(h). query(p(X div 2)). p(_)."),
                     "--format", "prolog")
    assert result.returncode == 0, result.stderr
    assert result.stdout == ("problog_result(h, 0.9744).\n"
                             "problog_result(p(X1 div 2), 1.0).\n")


# --- the command line as ProbLog users type it ------------------------------------------


def test_a_file_alone_is_a_query(tmp_path) -> None:
    result = doorlog(tmp_path, write(tmp_path, "0.3::a. query(a)."))
    assert (result.returncode, result.stdout) == (0, "a:\t0.3       \n")


def test_several_files_are_answered_one_by_one_or_combined(tmp_path) -> None:
    first = write(tmp_path, "0.3::a. query(a).", "first.pl")
    second = write(tmp_path, "b :- a. query(b).", "second.pl")
    one_by_one = doorlog(tmp_path, "query", first, second)
    assert one_by_one.returncode == 1  # second.pl alone calls an undefined a/0
    assert one_by_one.stdout == "Results for first.pl:\na:\t0.3       \n"
    assert "UnknownClause" in one_by_one.stderr
    combined = doorlog(tmp_path, "query", "--combine", first, second)
    assert combined.returncode == 0 and combined.stdout == "a:\t0.3       \nb:\t0.3       \n"


def test_standard_input_and_an_output_file(tmp_path) -> None:
    result = doorlog(tmp_path, "-", "-o", "out.txt", stdin="0.25::c. query(c).")
    assert result.returncode == 0 and result.stdout == ""
    assert (tmp_path / "out.txt").read_text() == "c:\t0.25      \n"


def test_version_and_unknown_options(tmp_path) -> None:
    version = doorlog(tmp_path, "--version")
    assert version.returncode == 0 and version.stdout.startswith("doorlog ")
    unknown = doorlog(tmp_path, "query", write(tmp_path, "a."), "--no-such-option")
    assert unknown.returncode == 2
    assert unknown.stderr.startswith("usage: doorlog query")
    assert "--no-such-option" in unknown.stderr


def test_a_program_without_queries_warns(tmp_path) -> None:
    result = doorlog(tmp_path, write(tmp_path, "0.3::a."))
    assert result.returncode == 0 and result.stdout == "\n"
    assert "no query/1" in result.stderr


def test_timeout_and_grounding_limits(tmp_path) -> None:
    items = ", ".join(map(str, range(200_000)))
    slow = write(tmp_path, f":- use_module(library(lists)). l([{items}]). "
                 "q :- l(L), member(X, L), member(Y, L), X > Y. query(q).", "slow.pl")
    result = doorlog(tmp_path, slow, "--timeout", "0.5")
    assert result.returncode == 1 and result.stderr.startswith("TimeLimitError: Timeout")
    nat = write(tmp_path, "nat(0). nat(s(X)) :- nat(X). query(nat(_)).", "nat.pl")
    result = doorlog(tmp_path, nat, "--max-passes", "10")
    assert result.returncode == 1
    assert "in 10 passes" in result.stderr and "--max-passes" in result.stderr
    assert len(result.stderr.splitlines()[0]) < 400


def test_directives_problog_accepts() -> None:
    text = (":- unknown(fail). :- dynamic(seen/1). :- discontiguous(a/0). 0.3::a. "
            "b :- a, undefined(1). c :- seen(x). d :- \\+ undefined(2). "
            "query(b). query(c). query(d).")
    assert Program.from_string(text).query() == {"b": 0.0, "c": 0.0, "d": 1.0}


def test_an_unsupported_directive_names_itself_and_its_line() -> None:
    from doorlog import DoorlogError

    with pytest.raises(DoorlogError, match=r"Unsupported directive :- foo\(bar\)") as info:
        Program.from_string("a.\n:- foo(bar).\n")
    assert info.value.location.line == 2
