"""``library(db)``: predicates whose facts are the rows of a CSV file or SQLite tables.

``csv_load(+File, +Name)`` defines ``Name/N``, N the CSV file's number of
columns, with one fact per data row; ``sqlite_load(+File)`` defines a
predicate per table of an SQLite database, named as the table.  Both are
meant as directives (``:- csv_load('people.csv', person).``), and a relative
File is found from the folder of the program that loaded the library.

The values are ProbLog's: a CSV column holds integers, floats or text as its
first data row does (text stripped of surrounding blanks; a later row that
does not fit is an error naming its line), and SQLite gives each value its
stored type.  Text becomes an atom.  Unlike ProbLog 2.3, whose atoms from a
database are a quoted kind that matches no atom of the program
(``person(X, _), likes(X)`` finds nobody there), doorlog's are the program's
own atoms.  SQL NULL becomes the atom ``null``.

A CSV file is read once into memory, with an index on each column built the
first time a call binds it; an SQLite table is queried at each call, with the
bound columns in the WHERE clause (so its own indexes serve), through a
read-only connection: the database file is never written.
"""

from __future__ import annotations

import csv
import sqlite3
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from doorlog.errors import DoorlogError, InvalidFileError, InvalidValue, Location
from doorlog.grounding.builtins import (
    BUILTINS,
    CONTROL,
    DATABASE_BUILTINS,
    Args,
    check_mode,
    unified,
)
from doorlog.grounding.builtins.atoms import text_of
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.unify import Bindings
from doorlog.terms import Number, Term, Term_

Row = tuple[Term_, ...]


def install(db: ClauseDB, folder: Path | None) -> None:
    root = folder or Path.cwd()
    db.externs[("csv_load", 2)] = lambda args, goal: _csv_load(db, root, args, goal)
    db.externs[("sqlite_load", 1)] = lambda args, goal: _sqlite_load(db, root, args, goal)


def _value(value: object) -> Term_:
    """A database value as a term: numbers as numbers, text (and anything else
    SQLite stores) as an atom, NULL as ``null``."""
    if value is None:
        return Term("null")
    if type(value) in (int, float):
        return Number(value)
    return Term(value if isinstance(value, str) else str(value))


def _define(db: ClauseDB, name: str, arity: int, rows: Callable[[Args], Iterable[Row]],
            goal: Term) -> None:
    """Make ``name/arity`` the predicate whose facts ``rows`` gives for a call."""
    key = (name, arity)
    if (key in db and key not in db.externs) or any(
            key in table for table in (BUILTINS, CONTROL, DATABASE_BUILTINS)):
        raise DoorlogError(f"{goal.signature} cannot define {name}/{arity}: the program "
                           "already has that predicate", goal.location)

    def facts(args: Args, call: Term) -> Iterator[Bindings]:
        for row in rows(args):
            yield from unified(*zip(args, row, strict=True))

    db.externs[key] = facts


def _file(root: Path, name: Term_, goal: Term) -> Path:
    path = root / text_of(name)
    if not path.is_file():
        raise InvalidFileError(f"No such file: '{path}'", goal.location)
    return path


# --- CSV ----------------------------------------------------------------------------------


def _csv_load(db: ClauseDB, root: Path, args: Args, goal: Term) -> Iterator[Bindings]:
    check_mode(args, ["ss"], goal)
    path = _file(root, args[0], goal)
    header, rows = _read_csv(path, goal)
    _define(db, text_of(args[1]), len(header), _ColumnIndex(rows).matching, goal)
    yield {}


def _read_csv(path: Path, goal: Term) -> tuple[list[str], list[Row]]:
    """The header and the typed data rows (blank lines left out)."""
    lines: list[tuple[int, list[str]]] = []
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle)
            lines.extend((reader.line_num, row) for row in reader if row)
    except (UnicodeDecodeError, csv.Error) as error:
        raise InvalidFileError(f"Cannot read '{path}' as CSV: {error}", goal.location) from None
    except OSError as error:
        raise InvalidFileError(f"Cannot read '{path}': {error.strerror or error}",
                               goal.location) from None
    if not lines:
        raise InvalidFileError(f"'{path}' has no header row", goal.location)
    header = lines[0][1]
    types: list[_Column] = []
    rows: list[Row] = []
    for number, fields in lines[1:]:
        where = Location(number, 1, str(path))
        if len(fields) != len(header):
            raise InvalidValue(f"Row has {len(fields)} fields, the header {len(header)}",
                               where)
        types = types or [_column_type(field) for field in fields]
        rows.append(tuple(column.value(field, name, where)
                          for column, field, name in zip(types, fields, header, strict=True)))
    return header, rows


@dataclass(frozen=True)
class _Column:
    """A CSV column's type, taken from its first data row (ProbLog's rule)."""

    kind: str
    convert: Callable[[str], int | float] | None
    """int or float; None for text."""

    def value(self, text: str, column: str, where: Location) -> Term_:
        if self.convert is None:
            return Term(text.strip())
        try:
            return Number(self.convert(text))
        except ValueError:
            raise InvalidValue(f"Column {column!r} holds {self.kind} (as in the first row), "
                               f"not {text!r}", where) from None


def _column_type(first: str) -> _Column:
    for kind, convert in (("integers", int), ("numbers", float)):
        try:
            convert(first)
        except ValueError:
            continue
        return _Column(kind, convert)
    return _Column("text", None)


class _ColumnIndex:
    """A table's rows, and an index per column built when a call first binds it."""

    def __init__(self, rows: list[Row]):
        self.rows = rows
        self.indexes: dict[int, dict[Term_, list[Row]]] = {}

    def matching(self, args: Args) -> Iterable[Row]:
        column = next((i for i, a in enumerate(args) if type(a) in (Term, Number)
                       and not (type(a) is Term and a.args)), None)
        if column is None:
            return self.rows
        index = self.indexes.get(column)
        if index is None:
            index = self.indexes[column] = {}
            for row in self.rows:
                index.setdefault(row[column], []).append(row)
        return index.get(_plain(args[column]), ())


def _plain(term: Term_) -> Term_:
    """An atom as the index holds it: unquoted (``'alice'`` finds ``alice``)."""
    return Term(term.functor) if type(term) is Term else term


# --- SQLite ---------------------------------------------------------------------------


def _sqlite_load(db: ClauseDB, root: Path, args: Args, goal: Term) -> Iterator[Bindings]:
    check_mode(args, ["s"], goal)
    path = _file(root, args[0], goal)
    try:
        connection = sqlite3.connect(path.resolve().as_uri() + "?mode=ro", uri=True,
                                     check_same_thread=False)
        tables = [name for (name,) in connection.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")
            if not name.startswith("sqlite_")]
        for table in tables:
            columns = [c[1] for c in connection.execute(f"PRAGMA table_info({_quoted(table)})")]
            _define(db, table, len(columns), _SQLiteTable(connection, table, columns).matching,
                    goal)
    except sqlite3.Error as error:
        raise InvalidFileError(f"Cannot read '{path}' as an SQLite database: {error}",
                               goal.location) from None
    yield {}


def _quoted(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


class _SQLiteTable:
    """A table, queried with the columns a call binds to numbers or atoms."""

    def __init__(self, connection: sqlite3.Connection, table: str, columns: list[str]):
        self.connection = connection
        self.select = (f"SELECT {', '.join(map(_quoted, columns))} FROM {_quoted(table)}")
        self.columns = columns

    def matching(self, args: Args) -> Iterable[Row]:
        tests, values = [], []
        for column, arg in zip(self.columns, args, strict=True):
            if type(arg) is Number or (type(arg) is Term and not arg.args):
                tests.append(f"{_quoted(column)} = ?")
                values.append(arg.value if type(arg) is Number else arg.functor)
        where = f" WHERE {' AND '.join(tests)}" if tests else ""
        try:
            rows = self.connection.execute(self.select + where, values).fetchall()
        except sqlite3.Error as error:
            raise InvalidFileError(f"Cannot read table {self.select.split()[-1]}: {error}"
                                   ) from None
        return [tuple(map(_value, row)) for row in rows]

