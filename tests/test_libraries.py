"""library(string), library(record), library(db), library(nocache) and the
list of libraries an unknown name gets.

Values are worked out by hand: the goals are deterministic (probability 1
for each answer) except where a probabilistic fact is combined with a row,
whose probability is then that fact's.  library(db) reads real CSV and
SQLite files written in ``tmp_path``.
"""

from __future__ import annotations

import pathlib
import re
import sqlite3

import pytest

from doorlog import DoorlogError, InvalidFileError, InvalidValue, Program


def answers(program: str, template: str, goal: str, folder=None) -> dict[str, float]:
    text = f"{program}\na({template}) :- {goal}.\nquery(a({template}))."
    results = Program.from_string(text, folder=folder).query()
    return {name[2:-1]: p for name, p in results.items() if p}


STRING = ":- use_module(library(string))."


@pytest.mark.parametrize("goal, template, expected", [
    # ProbLog's own predicates (ProbLog 2.3 gives the same for these)
    ("concat([a, b, 12], X)", "X", ["ab12"]),
    ("concat([f(x), \"s\", 1.5], X)", "X", ["'f(x)s1.5'"]),
    ("join('-', [x, y, z], X)", "X", ["'x-y-z'"]),
    ("str2lst(abc, L)", "L", ["[a, b, c]"]),
    ("lst2str([a, b, c], X)", "X", ["abc"]),
    ("str2int(\"42\", N)", "N", ["42"]),
    # where ProbLog 2.3 crashes (str2int('42', N)) or gives quote characters
    ("str2int('42', N)", "N", ["42"]),
    ("str2lst('', L)", "L", ["[]"]),
    ("str2int(abc, N)", "N", []),
    # SWI-Prolog's string predicates
    ("split_string('a,b,,c', ',', '', P)", "P", ['["a", "b", "", "c"]']),
    ("split_string('/home//jan', '/', '', P)", "P", ['["", "home", "", "jan"]']),
    ("split_string('  hi  ', '', ' ', P)", "P", ['["hi"]']),
    ("string_concat(X, Y, \"ab\")", "X,Y", ['"","ab"', '"a","b"', '"ab",""']),
    ("string_length(\"abc\", N)", "N", ["3"]),
    ("string_chars(S, [a, b])", "S", ['"ab"']),
    ("string_codes(\"hi\", C)", "C", ["[104, 105]"]),
    ("atom_string(A, \"xy\")", "A", ["xy"]),
    ("atom_string(xy, S)", "S", ['"xy"']),
    ("string_to_atom(S, abc)", "S", ['"abc"']),
    ("number_string(N, \" 42 \")", "N", ["42"]),
    ("term_string(f(x, 'a b'), S)", "S", ['"f(x,\'a b\')"']),
    ("term_string(T, \"g(1)\")", "T", ["g(1)"]),
    ("string_lower(\"AbC\", S)", "S", ['"abc"']),
    ("string_upper(abc, S)", "S", ['"ABC"']),
    ("sub_string(\"hello\", 1, 3, A, S)", "A,S", ['1,"ell"']),
    ("string(\"a\")", "x", ["x"]),
    ("string(a)", "x", []),
])
def test_library_string(goal, template, expected):
    assert list(answers(STRING, template, goal)) == expected


def test_string_predicates_exist_only_in_programs_that_load_the_library():
    program = "concat(X, Y) :- Y = X.\na(Y) :- concat([a, b], Y).\nquery(a(_))."
    assert Program.from_string(program).query() == {"a([a, b])": 1.0}


RECORD = ":- use_module(library(record))."


@pytest.mark.parametrize("goal, template, expected", [
    ("recordz(k, a), recordz(k, b), recorda(k, c), findall(X, recorded(k, X), L)", "L",
     ["[c, a, b]"]),
    ("recordz(k, a, R), recordz(k, b), erase(R), findall(X, recorded(k, X), L)", "L",
     ["[b]"]),
    ("recordz(k, f(Y)), recorded(k, f(Z)), Z == Y", "x", []),  # a copy is stored
    ("recordz(k, f(1)), recordz(j, g), findall(K-X, recorded(K, X), L)", "L",
     ["[k-f(1), j-g]"]),
    ("recordz(k, a, R), instance(R, T)", "T", ["a"]),
    ("recordz(k, a, R), erase(R), \\+ erase(R)", "x", ["x"]),
    ("recordz(f(a), 1), recordz(f(b), 2), findall(X, recorded(f(a), X), L)", "L", ["[1]"]),
    ("recordz(k, a), recordz(j, b, R), erase(R), findall(K, current_key(K), L)", "L",
     ["[k]"]),
])
def test_library_record(goal, template, expected):
    assert list(answers(RECORD, template, goal)) == expected


def test_records_belong_to_one_program():
    text = f"{RECORD}\na(L) :- recordz(k, x), findall(X, recorded(k, X), L).\nquery(a(_))."
    first, second = Program.from_string(text), Program.from_string(text)
    assert first.query() == second.query() == {"a([x])": 1.0}


DB = ":- use_module(library(db))."


@pytest.fixture
def data(tmp_path):
    (tmp_path / "people.csv").write_text("name,age,score\nalice,30,1.5\n bob ,41,2\n\n",
                                         encoding="utf-8")
    connection = sqlite3.connect(tmp_path / "t.db")
    connection.execute("CREATE TABLE likes (who TEXT, what TEXT, n INTEGER)")
    connection.executemany("INSERT INTO likes VALUES (?, ?, ?)",
                           [("alice", "tea", 2), ("bob", "coffee", None), ("bob", "tea", 1)])
    connection.commit()
    connection.close()
    return tmp_path


@pytest.mark.parametrize("goal, template, expected", [
    ("person(X, A, S)", "X,A,S", ["alice,30,1.5", "bob,41,2.0"]),
    ("person(X, A, _), A > 35", "X", ["bob"]),
    ("person(bob, A, _)", "A", ["41"]),
    ("likes(bob, W, N)", "W,N", ["coffee,null", "tea,1"]),
    ("likes(W, tea, _)", "W", ["alice", "bob"]),
    ("person(X, _, _), likes(X, coffee, _)", "X", ["bob"]),  # rows join program atoms
])
def test_library_db_reads_csv_and_sqlite_files(data, goal, template, expected):
    program = f"{DB}\n:- csv_load('people.csv', person).\n:- sqlite_load('t.db')."
    assert list(answers(program, template, goal, folder=data)) == expected


def test_db_rows_combine_with_probabilistic_facts(data):
    program = (f"{DB}\n:- csv_load('people.csv', person).\n"
               "0.3::happy(X) :- person(X, A, _), A > 35.\nquery(happy(_)).")
    assert Program.from_string(program, folder=data).query() == pytest.approx(
        {"happy(bob)": 0.3})


def test_the_database_file_is_not_written(data):
    before = (data / "t.db").read_bytes()
    Program.from_string(f"{DB}\n:- sqlite_load('t.db').\nquery(likes(_, _, _)).",
                        folder=data).query()
    assert (data / "t.db").read_bytes() == before


@pytest.mark.parametrize("files, directive, error, where", [
    ({}, "csv_load('none.csv', p)", InvalidFileError, "No such file"),
    ({"bad.csv": "a,b\n1,2\n3\n"}, "csv_load('bad.csv', p)", InvalidValue,
     r"Row has 1 fields, the header 2 at 3:1 in .*bad.csv"),
    ({"bad.csv": "a\n1\nx\n"}, "csv_load('bad.csv', p)", InvalidValue,
     r"Column 'a' holds integers .*'x' at 3:1"),
    ({"bad.db": "not a database"}, "sqlite_load('bad.db')", InvalidFileError,
     "Cannot read .* as an SQLite database"),
    ({"p.csv": "a,b\n1,2\n"}, "csv_load('p.csv', atom_length)", DoorlogError,
     "cannot define atom_length/2"),
])
def test_db_errors_name_the_file_and_row(tmp_path, files, directive, error, where):
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    with pytest.raises(error, match=where):
        Program.from_string(f"{DB}\n:- {directive}.\n", folder=tmp_path).query()


def test_a_csv_file_the_system_cannot_read_is_a_located_error(tmp_path, monkeypatch):
    """An OSError while reading (permission denied, an I/O error) is an
    InvalidFileError at the directive, not an internal error."""
    (tmp_path / "p.csv").write_text("a,b\n1,2\n", encoding="utf-8")
    real_open = pathlib.Path.open

    def refused(self, *args, **kwargs):
        if self.name == "p.csv":
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "open", refused)
    with pytest.raises(InvalidFileError, match=r"Cannot read '.*p.csv': Permission denied "
                                               r"at 2:4"):
        Program.from_string(f"{DB}\n:- csv_load('p.csv', p).\n", folder=tmp_path).query()


def test_an_unknown_library_lists_the_libraries():
    with pytest.raises(DoorlogError) as caught:
        Program.from_string(":- use_module(library(strings)).")
    message = str(caught.value)
    assert message.startswith("Unknown library strings; the libraries are ")
    listed = message.split("the libraries are ")[1].split(" at ")[0].split(", ")
    for name in ("aggregate", "apply", "assert", "collect", "cut", "db", "lists", "nocache",
                 "record", "scope", "string"):
        assert name in listed
    assert listed == sorted(listed)


def test_a_library_loaded_twice_is_installed_once():
    program = f"{RECORD}\n{RECORD}\na(L) :- recordz(k, x), findall(X, recorded(k, X), L)."
    assert list(answers(program, "L", "a(L)")) == ["[x]"]


COLLECT = """:- use_module(library(collect)).
:- use_module(library(lists)).
0.3::p(1). 0.6::p(2). q(3).
r(X) :- p(X).
r(X) :- q(X).
"""


def test_collect_list_over_a_probabilistic_goal():
    # The list holds the answers of r/1 in each world: 3 always, 1 and 2 with p.
    program = COLLECT + "all_list(L) :- r(X) => list(X, L).\nquery(all_list(_))."
    assert Program.from_string(program).query() == pytest.approx({
        "all_list([1, 2, 3])": 0.3 * 0.6, "all_list([1, 3])": 0.3 * 0.4,
        "all_list([2, 3])": 0.7 * 0.6, "all_list([3])": 0.7 * 0.4})


def test_collect_by_group():
    program = COLLECT + ("grouped(G, L) :- (r(X), G is X mod 2) => G/list(X, L).\n"
                         "query(grouped(_, _)).")
    assert Program.from_string(program).query() == pytest.approx({
        "grouped(0,[2])": 0.6, "grouped(1,[1, 3])": 0.3, "grouped(1,[3])": 0.7})


def test_collect_with_a_collector_the_program_defines():
    program = COLLECT + """
    collect_total(Goal, Group, X, S) :- collect_list(Goal, Group, X, L), sum_list(L, S).
    total(S) :- r(X) => total(X, S).
    query(total(_)).
    """
    assert Program.from_string(program).query() == pytest.approx({
        "total(6)": 0.18, "total(4)": 0.12, "total(5)": 0.42, "total(3)": 0.28})


def test_collect_over_no_answers_has_no_answer_as_in_problog():
    program = ":- use_module(library(collect)).\n0.4::v(1).\n" \
              "l(L) :- v(X) => list(X, L).\nquery(l(_))."
    assert Program.from_string(program).query() == pytest.approx({"l([1])": 0.4})


def test_use_module_with_an_import_list_loads_the_library_as_problog(tmp_path):
    (tmp_path / "helpers.pl").write_text(":- module(helpers, [twice/2]).\n"
                                         "twice(X, Y) :- Y is 2 * X.\n", encoding="utf-8")
    program = """:- use_module(library(lists), [append/3]).
    :- use_module(library(apply), except([foldl/4])).
    :- use_module(helpers, [twice/2]).
    a(L, Y) :- append([1], [2], L), twice(3, Y).
    query(a(_, _))."""
    assert Program.from_string(program, folder=tmp_path).query() == {"a([1, 2],6)": 1.0}
    with pytest.raises(DoorlogError, match=r"use_module/2 takes a list of imports, not "
                                           r"append/3 at 1:1"):
        Program.from_string(":- use_module(library(lists), append/3).")


def test_dbreference_always_fails_as_in_problog():
    assert list(answers("", "x", "dbreference(X)")) == []


LISTS = ":- use_module(library(lists))."


@pytest.mark.parametrize("fast, clauses", [
    ("numlist(1, 5, L)", "lists_numlist(1, 5, L)"),
    ("numlist(-2, 1, L)", "lists_numlist(-2, 1, L)"),
    ("numlist(3, 3, L)", "lists_numlist(3, 3, L)"),
    ("numlist(4, 2, L)", "lists_numlist(4, 2, L)"),
    ("numlist(1, 3, [1|L])", "lists_numlist(1, 3, [1|L])"),
    ("numlist(1, 3, [2|L])", "lists_numlist(1, 3, [2|L])"),
    ("numlist(1.0, 3.0, L)", "lists_numlist(1.0, 3.0, L)"),
    ("numlist(1, 3.0, L)", "lists_numlist(1, 3.0, L)"),
    ("sum_list([1, 2, 3], L)", "lists_sum([1, 2, 3], 0, L)"),
    ("sum_list([], L)", "lists_sum([], 0, L)"),
    ("sum_list([0.1, 0.2, 0.3], L)", "lists_sum([0.1, 0.2, 0.3], 0, L)"),
    ("sum_list([1, 2.5, 100000000000000000000], L)",
     "lists_sum([1, 2.5, 100000000000000000000], 0, L)"),
    ("sum_list([1 + 2, 3], L)", "lists_sum([1 + 2, 3], 0, L)"),
    ("sum_list([1, 2], 3.0)", "lists_sum([1, 2], 0, 3.0)"),
])
def test_numlist_and_sum_list_in_one_step_give_what_their_clauses_give(fast, clauses):
    assert answers(LISTS, "L", fast) == answers(LISTS, "L", clauses)


def test_numlist_and_sum_list_of_ten_thousand_numbers():
    assert answers(LISTS, "S", "numlist(1, 10000, L), sum_list(L, S)") == {"50005000": 1.0}


@pytest.mark.parametrize("goal, error", [
    ("numlist(X, 3, L)", "Invalid argument types for call to '</2'"),
    ("sum_list([a], S)", "Unknown function 'a'/0"),
    ("sum_list([1|T], S)", "Invalid argument types for call to 'is/2'"),
])
def test_numlist_and_sum_list_outside_the_one_step_cases_keep_their_errors(goal, error):
    with pytest.raises(DoorlogError, match=re.escape(error)):
        answers(LISTS, "x", goal)
