"""ProbLog programs as ProbLog users write them, printed as ProbLog prints them."""

from __future__ import annotations

import pytest
from test_cli import doorlog, write

from doorlog import Program
from doorlog.cli import prolog_float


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
    ("f((a;b))", "f((a; b))"), ("'[]'", "'[]'"), ("[]", "[]"), ("- 1", "- 1"), ("-1", "-1"),
    ("-(1)", "- 1"), ("-(-(1))", "- - 1"), ("a- -1", "a- -1"), ("1 rdiv 2", "1 rdiv 2"),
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
