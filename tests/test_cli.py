"""End-to-end tests of ``python -m doorlog.cli``, through a real subprocess.

Scripts written for ``problog`` parse its output and its error lines, so the
command line's layout, exit codes and stderr are part of the interface; these
tests pin them down from outside the process, as a user's script sees them.
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / "src"

PROGRAM = """\
0.5::a.
q(2) :- a.
q(10).
1/3::r.
query(q(2)).
query(q(10)).
query(r).
"""


def doorlog(cwd: pathlib.Path, *args: str,
            stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    """Run the CLI in ``cwd`` with the repo's src first on PYTHONPATH."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(SRC), env.get("PYTHONPATH")) if p)
    return subprocess.run([sys.executable, "-m", "doorlog.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=60, input=stdin)


def write(tmp_path: pathlib.Path, text: str | bytes, name: str = "model.pl") -> str:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return name


def test_text_output_has_problogs_layout(tmp_path):
    result = doorlog(tmp_path, "query", write(tmp_path, PROGRAM))
    assert result.returncode == 0, result.stderr
    # Atoms right-aligned to the widest, ":", TAB, "%.8g" left-justified to 10,
    # lines in plain string order of the atom (q(10) before q(2)).
    assert result.stdout == (
        "q(10):\t1         \n"
        " q(2):\t0.5       \n"
        "    r:\t0.33333333\n"
    )


def test_json_output_maps_atoms_to_probabilities(tmp_path):
    result = doorlog(tmp_path, "query", write(tmp_path, PROGRAM), "--format", "json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == pytest.approx(
        {"q(10)": 1.0, "q(2)": 0.5, "r": 1 / 3}, abs=1e-12)


def test_prolog_output_lists_results_in_query_order(tmp_path):
    result = doorlog(tmp_path, "query", write(tmp_path, PROGRAM), "--format", "prolog")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    matches = [re.fullmatch(r"problog_result\((.+), (\S+)\)\.", line) for line in lines]
    assert all(matches), lines
    assert [m[1] for m in matches] == ["q(2)", "q(10)", "r"]
    values = [m[2] for m in matches]
    assert all(len(v.replace(".", "").lstrip("0")) <= 15 for v in values)  # 15 digits
    assert [float(v) for v in values] == pytest.approx([0.5, 1.0, 1 / 3], abs=1e-12)


ERRORS = {
    "syntax": ("b :- a(.\n", None),
    "unknown predicate": ("b :- a.\nquery(b).\n", "UnknownClause"),
    "probability over 1": ("1.5::a.\nquery(a).\n", None),
    "inconsistent evidence": ("0.5::a.\nevidence(a, true).\nevidence(a, false).\nquery(a).\n",
                              "InconsistentEvidenceError"),
    "inconsistent evidence, no query": ("0.5::a.\nevidence(a, true).\nevidence(a, false).\n",
                                        "InconsistentEvidenceError"),
    "missing file": (None, None),
    "not UTF-8": (b"\xff\xfe0.5::a.", None),
}


@pytest.mark.parametrize("case", ERRORS)
def test_errors_are_one_line_on_stderr_with_exit_1(tmp_path, case):
    text, class_name = ERRORS[case]
    name = "missing.pl" if text is None else write(tmp_path, text)
    result = doorlog(tmp_path, "query", name)
    assert result.returncode == 1
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert re.fullmatch(r"[A-Z][A-Za-z0-9]*: \S.*", lines[0]), lines
    if class_name:
        assert lines[0].startswith(f"{class_name}: ")
    if case == "syntax" and len(lines) > 1:
        # The source line and a caret under column 7, the unmatched "(".
        assert lines[1:] == ["b :- a(.", " " * 6 + "^"]
    else:
        assert len(lines) == 1, lines


def test_readme_example_gives_a_distribution_over_actions(tmp_path):
    result = doorlog(tmp_path, "query", str(ROOT / "examples" / "door_action.pl"))
    assert result.returncode == 0, result.stderr
    probabilities = {}
    for line in result.stdout.splitlines():
        atom, value = line.split(":\t")
        probabilities[atom.strip()] = float(value)
    actions = {atom: p for atom, p in probabilities.items() if atom.startswith("action(")}
    assert len(actions) >= 2, result.stdout
    assert all(0.0 <= p <= 1.0 for p in actions.values())
    assert sum(actions.values()) == pytest.approx(1.0, abs=1e-7)  # %.8g rounding


# --- doorlog learn ----------------------------------------------------------------------

MODEL = """\
% a coin and a rule
t(_)::heads.
t(0.5)::win :- heads.
"""
EXAMPLES = """\
evidence(heads, true).
evidence(win, true).
---
evidence(heads, true).
evidence(win, false).
---
evidence(heads, false).
---
evidence(heads, true).
evidence(win, true).
"""


def test_learn_writes_the_learnt_model_and_reports_likelihood(tmp_path):
    write(tmp_path, EXAMPLES, "data.ev")
    result = doorlog(tmp_path, "learn", write(tmp_path, MODEL), "data.ev", "-o", "out.pl")
    assert result.returncode == 0, result.stderr
    learnt = (tmp_path / "out.pl").read_text()
    assert learnt == "% a coin and a rule\n0.75::heads.\n0.6666666666666666::win :- heads.\n"
    assert "log-likelihood: " in result.stdout and "iterations: " in result.stdout
    assert result.stderr == ""  # progress only for runs over doorlog.progress.DELAY
    query = doorlog(tmp_path, "query", write(tmp_path, learnt + "query(win).\n", "q.pl"))
    assert query.stdout == "win:\t0.5       \n"


def test_learn_json_summary(tmp_path):
    write(tmp_path, EXAMPLES, "data.ev")
    result = doorlog(tmp_path, "learn", write(tmp_path, MODEL), "data.ev", "--json",
                     "--max-iter", "1")
    summary = json.loads(result.stdout)
    assert summary["iterations"] == 1
    assert summary["weights"] == pytest.approx({"heads": 0.75, "win :- heads": 2 / 3})
    assert len(summary["log_likelihoods"]) == 2


def test_learn_errors_are_one_line_and_leave_no_output_file(tmp_path):
    write(tmp_path, "evidence(heads, true).\n---\nevidence(heads, yes).\n", "bad.ev")
    result = doorlog(tmp_path, "learn", write(tmp_path, MODEL), "bad.ev", "-o", "out.pl")
    assert result.returncode == 1
    assert result.stderr.startswith("DoorlogError: Evidence value must be true or false, "
                                    "not yes at 3:1 in bad.ev.")
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out.pl").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_learn_leaves_an_impossible_example_out_with_a_warning_or_fails_if_strict(tmp_path):
    write(tmp_path, "evidence(heads, true).\n---\nevidence(never, true).\n", "data.ev")
    model = write(tmp_path, MODEL + "never :- fail.\n")
    for options in ([], ["--skip-inconsistent"]):
        skipped = doorlog(tmp_path, "learn", model, "data.ev", "-o", "out.pl", *options)
        assert skipped.returncode == 0, skipped.stderr
        assert skipped.stderr == ("Warning: example data.ev:3 left out: it is impossible "
                                  "(never is never true but observed true)\n")
        assert "skipped 1 impossible examples: data.ev:3" in skipped.stdout
    failed = doorlog(tmp_path, "learn", model, "data.ev", "--strict")
    assert failed.returncode == 1
    assert failed.stderr == ("InconsistentEvidenceError: Example data.ev:3 is impossible: "
                             "never is never true but observed true.\n")


def test_learn_without_output_prints_only_the_learnt_program_on_stdout(tmp_path):
    write(tmp_path, EXAMPLES, "data.ev")
    result = doorlog(tmp_path, "learn", write(tmp_path, MODEL), "data.ev")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "% a coin and a rule\n0.75::heads.\n0.6666666666666666::win :- heads.\n"
    assert "log-likelihood: " in result.stderr and "iterations: 2" in result.stderr
    quiet = doorlog(tmp_path, "learn", write(tmp_path, MODEL), "data.ev", "--quiet")
    assert quiet.stdout == result.stdout and quiet.stderr == ""


def test_learn_names_the_parameters_without_data(tmp_path):
    write(tmp_path, "evidence(heads, true).\n", "data.ev")
    result = doorlog(tmp_path, "learn", write(tmp_path, MODEL + "t(0.3)::lose :- fail.\n"),
                     "data.ev", "-o", "out.pl")
    assert "no support (value kept): lose :- fail\n" in result.stdout


# --- applications: the door commands come through a hook ---------------------------

def test_the_engines_command_line_imports_nothing_from_an_application():
    import ast

    tree = ast.parse((SRC / "doorlog" / "cli.py").read_text())
    modules = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    modules |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names}
    assert not any(m and m.startswith("doorlog.door") for m in modules)


def test_a_plain_query_loads_no_application_no_numpy_no_metadata(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(SRC))
    result = subprocess.run([sys.executable, "-X", "importtime", "-m", "doorlog.cli", "query",
                             write(tmp_path, PROGRAM)], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    imported = {line.rsplit("|", 1)[-1].strip() for line in result.stderr.splitlines()
                if line.startswith("import time:")}
    assert "doorlog.program" in imported
    for heavy in ("doorlog.door", "numpy", "importlib.metadata"):
        assert heavy not in imported


def test_help_lists_the_commands_applications_register(tmp_path):
    result = doorlog(tmp_path, "--help")
    assert result.returncode == 0
    assert "predict" in result.stdout and "experiment" in result.stdout
    learn = doorlog(tmp_path, "learn", "--help")
    assert ".csv examples (door)" in learn.stdout and "--thresholds" in learn.stdout


def test_an_application_adds_a_command_and_a_learn_format_through_the_hook(capsys):
    from doorlog import cli

    parser = cli._parser(with_applications=False)
    commands = next(a for a in parser._actions if a.dest == "command")
    hook = cli.CommandLine(commands, commands.choices["learn"], "demo")
    hello = hook.add_command("hello", help="say hello")
    hello.set_defaults(run=lambda args: print("hello") or 0)
    group = hook.add_learn_format(".demo", lambda args: print(f"demo {args.level}") or 0,
                                  "demo examples")
    group.add_argument("--level", type=int, default=1)
    for argv, out in ((["hello"], "hello\n"), (["learn", "m.pl", "x.DEMO", "--level", "3"],
                                               "demo 3\n")):
        args = parser.parse_args(argv)
        assert args.run(args) == 0
        assert capsys.readouterr().out == out


# --- progress ----------------------------------------------------------------------------

def test_progress_is_silent_at_first_then_plain_lines_at_most_once_an_interval():
    import io

    from doorlog.progress import Progress

    quiet_start = io.StringIO()
    progress = Progress("EM", stream=quiet_start)
    progress.update(1, "fast")
    assert quiet_start.getvalue() == ""              # within DELAY: nothing
    lines = io.StringIO()
    progress = Progress("experiment", total=3, stream=lines, delay=0.0, interval=3600.0)
    for done in (1, 2, 3):
        progress.update(done, f"step {done}")
    assert lines.getvalue() == "experiment 1/3: step 1\nexperiment 3/3: step 3\n"
    silent = io.StringIO()
    Progress("x", total=1, stream=silent, quiet=True, delay=0.0).update(1, "done")
    assert silent.getvalue() == ""


def test_arguments_reach_cmd_args_as_with_problog_a(tmp_path):
    name = write(tmp_path, "args(L) :- cmd_args(L).\nquery(args(_)).\n")
    result = doorlog(tmp_path, "query", name, "-a", "foo", "--arg", "2")
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["args([foo,", "'2']):", "1"]
    assert doorlog(tmp_path, name).stdout.split() == ["args([]):", "1"]


def test_printing_builtins_write_to_stdout_before_the_results(tmp_path):
    name = write(tmp_path, "p :- writeln('hello world').\nquery(p).\n")
    result = doorlog(tmp_path, name)
    assert result.stdout.splitlines()[0] == "hello world"
    assert result.stdout.split()[-2:] == ["p:", "1"]
