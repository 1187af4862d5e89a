"""Builtins on text (atom_length/2, atom_concat/3, sub_atom/5 ...), printing,
error/N, numbervars/3, subsumes_term/2, cmd_args/1, nocache, and directives
that run goals.

Values are worked out by hand: each goal is deterministic, so every answer
the query lists has probability 1, and the answers are those of Prolog
(ISO/SWI-Prolog for the text builtins ProbLog 2.3 does not have).
"""

from __future__ import annotations

import pytest

from doorlog import CallModeError, DoorlogError, InvalidArgumentType, Program, UserError


def answers(goal: str, template: str, arguments: tuple[str, ...] = ()) -> list[str]:
    """The answers of ``goal`` as ``template`` is written, in doorlog's order."""
    text = f"a({template}) :- {goal}.\nquery(a({template}))."
    results = Program.from_string(text, arguments=arguments).query()
    assert set(results.values()) <= {0.0, 1.0}, results  # (a ground query that fails: 0)
    return [name[2:-1] for name, p in results.items() if p == 1.0]


@pytest.mark.parametrize("goal, template, expected", [
    ("atom_length(hello, N)", "N", ["5"]),
    ("atom_length(42, N)", "N", ["2"]),
    ("atom_length('', N)", "N", ["0"]),
    ("atom_concat(foo, bar, X)", "X", ["foobar"]),
    ("atom_concat(X, b, ab)", "X", ["a"]),
    ("atom_concat(a, X, ab)", "X", ["b"]),
    ("atom_concat(X, Y, ab)", "X,Y", ["'',ab", "a,b", "ab,''"]),
    ("atom_concat(X, 2, '12')", "X", ["'1'"]),
    ("sub_atom(abcde, B, 2, A, S)", "B,A,S", ["0,3,ab", "1,2,bc", "2,1,cd", "3,0,de"]),
    ("sub_atom(abab, B, L, A, ab)", "B,L,A", ["0,2,2", "2,2,0"]),
    ("sub_atom(abc, 1, L, 0, S)", "L,S", ["2,bc"]),
    ("atom_chars(X, [a, b])", "X", ["ab"]),
    ("atom_chars(ab, L)", "L", ["[a, b]"]),
    ("atom_codes(ab, L)", "L", ["[97, 98]"]),
    ("atom_codes(X, [104, 105])", "X", ["hi"]),
    ("number_codes(N, \"12\")", "N", ["12"]),
    ("number_chars(N, ['1', '.', '5'])", "N", ["1.5"]),
    ("upcase_atom('aB', X)", "X", ["'AB'"]),
    ("downcase_atom('aB', X)", "X", ["ab"]),
    ("char_code(C, 97)", "C", ["a"]),
    ("char_code(b, C)", "C", ["98"]),
    ("term_to_atom(T, 'g(1, foo)')", "T", ["g(1,foo)"]),
    ("term_to_atom(f(a, 'b c'), A)", "A", ["'f(a,\\'b c\\')'"]),
    ("atom_to_term('p(X, Y, X)', T, B), T = p(1, 2, Z)", "Z", ["1"]),
    ("atom_number(A, 5)", "A", ["'5'"]),
    ("atom_number('3.0', N)", "N", ["3"]),
])
def test_text_builtins(goal, template, expected):
    assert answers(goal, template) == expected


@pytest.mark.parametrize("goal, error", [
    ("atom_length(X, N)", CallModeError),
    ("atom_length(f(a), N)", InvalidArgumentType),
    ("atom_concat(X, Y, Z)", CallModeError),
    ("atom_chars(X, [a|_])", CallModeError),
    ("char_code(C, -1)", InvalidArgumentType),
    ("number_codes(N, \"1x\")", InvalidArgumentType),
])
def test_text_builtins_refuse_bad_arguments_with_a_located_error(goal, error):
    with pytest.raises(error, match="at 1:"):
        answers(goal, "x")


def test_a_failing_text_test_fails():
    assert answers("atom_concat(X, c, ab)", "X") == []
    assert answers("sub_atom(abc, B, L, A, d)", "B") == []
    assert answers("atom_number(abc, N)", "N") == []


def test_write_family_prints_to_stdout_as_problog(capsys):
    program = """
    p :- write(hello), write(' '), write('a b', f(Y, 'C d'), "str", [1, 2]), nl,
         writenl(done, 1.5), writeln(x).
    query(p).
    """
    assert Program.from_string(program).query() == {"p": 1.0}
    # Atoms as arguments print bare, inner atoms quoted, strings with their quotes.
    assert capsys.readouterr().out == "hello a b f(X1,'C d') \"str\" [1, 2]\ndone 1.5\nx\n"


def test_printed_variables_are_numbered_per_call_as_problog(capsys):
    program = """
    p :- write(g(A, B, A)), nl, X = h(C), writeln(X), write(A, B, f(A)), nl.
    q(X) :- writeln(X).
    query(p). query(q(_)).
    """
    Program.from_string(program).query()
    assert capsys.readouterr().out == "g(X1,X2,X1)\nh(X1)\nX1 X2 f(X1)\nX1\n"


def test_printing_follows_the_proof_depth_first_as_problog(capsys):
    """ProbLog 2.3 prints x(1) b(1) x(2) b(2): each answer of a(X) is carried through
    the rest of the body before the next one."""
    program = """
    a(1). a(2).
    b(X) :- write(b(X)), nl.
    p :- a(X), write(x(X)), nl, b(X).
    query(p).
    """
    Program.from_string(program).query()
    assert capsys.readouterr().out == "x(1)\nb(1)\nx(2)\nb(2)\n"


def test_debugprint_goes_to_stderr(capsys):
    Program.from_string("p :- debugprint(a, 'b c'). query(p).").query()
    captured = capsys.readouterr()
    assert (captured.out, captured.err) == ("", "a 'b c'\n")


def test_error_stops_with_the_programs_message():
    with pytest.raises(UserError, match=r"^bad value 42 at 1:6"):
        Program.from_string("p :- error(bad, ' value ', 42). query(p).").query()


@pytest.mark.parametrize("goal, template, expected", [
    ("numbervars(f(X, Y, X), 3, T)", "T", ["f('$Var'(3),'$Var'(4),'$Var'(3))"]),
    ("numbervars(f(X, Y), T), var(X)", "T", ["f('$Var'(0),'$Var'(1))"]),
    ("varnumbers(f('$Var'(0), '$Var'(1), '$Var'(0)), f(A, B, C)), A == C, A \\== B",
     "x", ["x"]),
    ("subsumes_term(f(_), f(a))", "x", ["x"]),
    ("subsumes_term(f(a), f(_))", "x", []),
    ("subsumes_term(X, f(X))", "x", []),  # ISO (ProbLog 2.3 succeeds)
    ("subsumes_term(f(X, Y), f(Z, Z))", "x", ["x"]),
    ("subsumes_term(f(Z, Z), f(X, Y))", "x", []),
    ("subsumes_term(f(X), f(Y)), var(X)", "x", ["x"]),  # binds nothing
])
def test_numbervars_and_subsumption(goal, template, expected):
    assert answers(goal, template) == expected


def test_cmd_args_gives_the_programs_arguments_as_atoms():
    assert answers("cmd_args(L)", "L", ("x", "1")) == ["[x, '1']"]
    assert answers("cmd_args(L)", "L") == ["[]"]
    assert answers("cmd_args([x, Y])", "Y", ("x", "1")) == ["'1'"]


def test_nocache_is_accepted_and_changes_no_answer():
    program = """
    :- use_module(library(nocache)).
    0.5::a. 0.4::b.
    p :- a. p :- b.
    q :- nocache(p, 0), p.
    query(q).
    """
    assert Program.from_string(program).query() == pytest.approx({"q": 0.7})  # 1 - 0.5*0.6
    with pytest.raises(CallModeError):
        Program.from_string("q :- nocache(P, 0). query(q).").query()


def test_a_directive_runs_a_goal_of_builtins_once_as_the_program_loads(capsys):
    Program.from_string(":- writeln(loading), X is 2 + 3, writeln(X).\nquery(true).")
    assert capsys.readouterr().out == "loading\n5\n"


def test_a_directive_calling_program_predicates_is_still_refused():
    with pytest.raises(DoorlogError, match=r"Unsupported directive :- p.* at 2:1"):
        Program.from_string("p.\n:- p.\n")
