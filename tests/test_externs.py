"""Python externs as ProbLog users write them: ``:- use_module('m.py').`` with
``problog.extern``'s decorators, without ProbLog installed.

Values are worked out by hand from the Python functions; where a
probabilistic fact feeds a call, the answer's probability is that of the
facts its arguments came from.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import textwrap

import pytest

from doorlog import ExternError, InvalidFileError, Program

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"


def doorlog(cwd: pathlib.Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(SRC), env.get("PYTHONPATH")) if p)
    return subprocess.run([sys.executable, "-m", "doorlog.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=60)


MODULE = '''\
from problog.extern import problog_export, problog_export_nondet, problog_export_raw
from problog.logic import Constant, Term


@problog_export('+int', '+int', '-int')
def add(a, b):
    return a + b


@problog_export('+int', '-int', '-int')
def divide(a):
    return a // 3, a % 3


@problog_export_nondet('+int', '+int', '-int')
def in_range(a, b):
    return list(range(a, b))


@problog_export('+str', '-str')
def shout(s):
    return s.upper() + '!'


@problog_export('+list', '-int')
def total(xs):
    return sum(xs)


@problog_export('+int', '-list')
def upto(n):
    return list(range(n))


@problog_export('+float', '-float')
def half(x):
    return x / 2


@problog_export('+term', '-term')
def wrap(t):
    return Term('w', t, Constant(1))


@problog_export_raw('+int', '+int')
def pairs(a, b, **kwargs):
    for x in range(2):
        for y in range(2):
            if (a is None or a == x) and (b is None or b == y):
                yield (x, y)


@problog_export('-int')
def counter():
    global calls
    calls = globals().get('calls', 0) + 1
    return calls


@problog_export('+int', '-int')
def inverse(x):
    return 1 // x


@problog_export('+int', '-int')
def bad_result(x):
    return 'not a number'
'''


def run(tmp_path, program: str, module: str = MODULE, name: str = "mylib.py"):
    (tmp_path / name).write_text(module, encoding="utf-8")
    return Program.from_string(program, folder=tmp_path).query()


def answers(tmp_path, goal: str, template: str) -> list[str]:
    results = run(tmp_path, f":- use_module('mylib.py').\na({template}) :- {goal}.\n"
                            f"query(a({template})).")
    assert set(results.values()) <= {0.0, 1.0}
    return [name[2:-1] for name, p in results.items() if p == 1.0]


@pytest.mark.parametrize("goal, template, expected", [
    ("add(2, 3, X)", "X", ["5"]),
    ("add(2, 3, 5)", "x", ["x"]),
    ("add(2, 3, 6)", "x", []),  # an output given is checked
    ("divide(7, Q, R)", "Q,R", ["2,1"]),
    ("in_range(1, 4, X)", "X", ["1", "2", "3"]),
    ("in_range(1, 4, 2)", "x", ["x"]),
    ("in_range(4, 1, X)", "X", []),
    ("shout(hello, Y)", "Y", ["'HELLO!'"]),
    ("shout(\"hi\", Y)", "Y", ["'HI!'"]),
    ("total([1, 2, 3], N)", "N", ["6"]),
    ("upto(3, L)", "L", ["[0, 1, 2]"]),
    ("half(3.0, Y)", "Y", ["1.5"]),
    ("wrap(f(x), T)", "T", ["w(f(x),1)"]),
    ("pairs(X, Y)", "X,Y", ["0,0", "0,1", "1,0", "1,1"]),
    ("pairs(1, Y)", "Y", ["0", "1"]),
])
def test_exports_as_problog_defines_them(tmp_path, goal, template, expected):
    assert answers(tmp_path, goal, template) == expected


def test_externs_combine_with_probabilistic_facts(tmp_path):
    program = """:- use_module('mylib.py').
    0.3::c(1). 0.6::c(2).
    q(Z) :- c(X), c(Y), X < Y, add(X, Y, Z).
    query(q(_)).
    """
    assert run(tmp_path, program) == pytest.approx({"q(3)": 0.18})


def test_a_module_without_its_suffix_is_found(tmp_path):
    assert run(tmp_path, ":- use_module(mylib).\nquery(add(1, 1, _)).") == {"add(1,1,2)": 1.0}


def test_each_program_has_its_own_module_state(tmp_path):
    program = ":- use_module('mylib.py').\nquery(counter(_))."
    assert run(tmp_path, program) == run(tmp_path, program) == {"counter(1)": 1.0}


def test_problog_names_are_put_back_after_loading(tmp_path):
    before = {name: sys.modules.get(name) for name in ("problog", "problog.extern")}
    run(tmp_path, ":- use_module('mylib.py').")
    assert {name: sys.modules.get(name) for name in before} == before


def test_an_installed_problog_is_not_used_and_stays_in_place(tmp_path, monkeypatch):
    import types

    fake = types.ModuleType("problog.extern")  # ProbLog's own, which must not be called
    monkeypatch.setitem(sys.modules, "problog", types.ModuleType("problog"))
    monkeypatch.setitem(sys.modules, "problog.extern", fake)
    assert run(tmp_path, ":- use_module('mylib.py').\nquery(add(1, 2, _)).") == {
        "add(1,2,3)": 1.0}
    assert sys.modules["problog.extern"] is fake


def test_doorlog_extern_may_be_imported_directly(tmp_path):
    module = "from doorlog.extern import problog_export\n\n" \
             "@problog_export('+int', '-int')\ndef twice(x):\n    return 2 * x\n"
    assert run(tmp_path, ":- use_module('d.py').\nquery(twice(4, _)).", module, "d.py") == {
        "twice(4,8)": 1.0}


@pytest.mark.parametrize("module, error", [
    ("def f(:\n    pass\n", r"does not compile: .* at 1:7 in .*bad.py"),
    ("import numpyy\n", r"cannot import numpyy.* at 1:1 in .*bad.py"),
    ("from problog.engine import x\n", r"offers ProbLog's problog.extern and problog.logic only"),
    ("x = 1\ny = 1 / 0\n", r"failed while loading: ZeroDivisionError.* at 2:1 in .*bad.py"),
    ("from problog.extern import problog_export\n\n@problog_export('+integer')\n"
     "def f(x):\n    return x\n", r"not an argument mode: '\+integer'.* at 3:1"),
    ("from problog.extern import problog_export\n\n@problog_export('-int', '+int')\n"
     "def f(x):\n    return x\n", r"inputs \(\+\) come before outputs.* at 3:1"),
    ("from problog.extern import problog_export\n\n@problog_export('+int', '-int')\n"
     "def atom_length(x):\n    return x\n", r"exports atom_length/2, which is a builtin"),
])
def test_a_faulty_module_is_an_error_naming_the_module_and_line(tmp_path, module, error):
    with pytest.raises(ExternError, match=error):
        run(tmp_path, ":- use_module('bad.py').", module, "bad.py")


def test_a_malformed_export_is_a_doorlog_error_where_it_is_made(tmp_path):
    """The decorators' own errors are ExternErrors (and still ValueErrors), so the
    loader reports them as what they are, not as a module that crashed."""
    from doorlog.extern import ExportError, ResultError, problog_export

    with pytest.raises(ExternError) as caught:
        problog_export("+integer")
    assert isinstance(caught.value, ExportError | ValueError)
    assert issubclass(ResultError, ExternError)
    with pytest.raises(ExternError) as caught:
        run(tmp_path, ":- use_module('bad.py').", "from problog.extern import problog_export"
            "\n\n@problog_export('+int', '+bogus')\ndef f(x, y):\n    return x\n", "bad.py")
    assert str(caught.value).startswith("Python module bad.py: not an argument mode: '+bogus'")
    assert "failed while loading" not in str(caught.value)


def test_an_exception_in_a_call_names_the_function_its_line_and_the_call(tmp_path):
    with pytest.raises(ExternError, match=r"inverse/2 \(Python, mylib.py\) raised "
                       r"ZeroDivisionError: .*\(called as inverse\(0,X\) at 2:9\) "
                       r"at 62:1 in .*mylib.py"):
        answers(tmp_path, "inverse(0, X)", "X")
    with pytest.raises(ExternError, match=r"bad_result/2 .* returned 'not a number' for an "
                       r"argument of type int"):
        answers(tmp_path, "bad_result(1, X)", "X")
    with pytest.raises(ExternError, match="returned 6.5 for an argument of type int"):
        answers(tmp_path, "total([1, 2.5, 3], N)", "N")


def test_an_input_of_the_wrong_type_is_a_located_mode_error(tmp_path):
    with pytest.raises(Exception, match=r"Invalid argument types for call to 'add/3'.*at 2:9"):
        answers(tmp_path, "add(X, 1, Y)", "Y")


def test_a_python_file_is_never_read_as_prolog(tmp_path):
    (tmp_path / "mylib.py").write_text("p.\n", encoding="utf-8")
    for directive in ("consult('mylib.py')", "['mylib.py']"):
        with pytest.raises(InvalidFileError, match="'mylib.py' is a Python module: load it "
                                                   "with use_module"):
            Program.from_string(f":- {directive}.", folder=tmp_path)


def test_cli_runs_a_problog_extern_program(tmp_path):
    (tmp_path / "mylib.py").write_text(MODULE, encoding="utf-8")
    (tmp_path / "m.pl").write_text(textwrap.dedent("""\
        :- use_module('mylib.py').
        r(X) :- in_range(1, 3, X).
        query(r(_)).
        bad :- inverse(0, _).
        """), encoding="utf-8")
    result = doorlog(tmp_path, "m.pl")
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["r(1):", "1", "r(2):", "1"]
    (tmp_path / "e.pl").write_text(":- use_module('mylib.py').\nquery(inverse(0, _)).\n",
                                   encoding="utf-8")
    failed = doorlog(tmp_path, "e.pl")
    assert failed.returncode == 1 and failed.stdout == ""
    assert failed.stderr.count("\n") == 1 and "Traceback" not in failed.stderr
    assert failed.stderr.startswith("ExternError: inverse/2 (Python, mylib.py) raised")
