"""Loading programs: source files and texts into a clause database.

The loader is where text meets the clause database: it parses, runs the load
directives (``:- use_module(library(lists)).``, ``:- consult(file).``,
``:- [file].``) and hands every other clause to ``clausedb.add_clause``.
"""

from __future__ import annotations

from pathlib import Path

from doorlog.errors import DoorlogError, InvalidFileError, Location
from doorlog.grounding.clausedb import ClauseDB, add_clause
from doorlog.parser import parse_program
from doorlog.terms import TRUE, Term, Term_, list_items

LIBRARY = Path(__file__).resolve().parent / "library"


def load_text(db: ClauseDB, text: str, file: str | None, folder: Path | None) -> None:
    """Parse a program text and add its clauses to ``db``."""
    load_clauses(db, parse_program(text, file), folder)


def load_file(db: ClauseDB, path: Path, location: Location | None = None,
              main: bool = True) -> str | None:
    """Load a program file once (later loads of the same file are no-ops).

    Positions in the main file are plain ``L:C``, as ProbLog writes them;
    positions in consulted files also name the file.  Returns the file's
    text, or None if it was loaded before.
    """
    path = path.resolve()
    if path in db.loaded:
        return None
    db.loaded.add(path)
    text = read_source(path, location)
    load_text(db, text, None if main else str(path), path.parent)
    return text


def load_clauses(db: ClauseDB, clauses: list[Term_], folder: Path | None) -> None:
    """Add parsed clause terms to ``db``, executing the load directives."""
    for term in clauses:
        if type(term) is not Term:
            raise DoorlogError(f"Not a clause: {term}", getattr(term, "location", None))
        if term.functor == ":-" and term.arity == 1:
            _directive(db, term.args[0], folder, term.location)
        elif term.functor == ":-" and term.arity == 2:
            add_clause(db, term.args[0], term.args[1], term.location)
        else:
            add_clause(db, term, TRUE, term.location)


def _directive(db: ClauseDB, goal: Term_, folder: Path | None, location) -> None:
    if type(goal) is Term and goal.functor == "use_module" and goal.arity == 1:
        _use_module(db, goal.args[0], folder, location)
    elif type(goal) is Term and goal.functor == "consult" and goal.arity == 1:
        for target in list_items(goal.args[0])[0] or [goal.args[0]]:
            load_file(db, _resolve(target, folder, location), location, main=False)
    elif type(goal) is Term and goal.functor == "." and goal.arity == 2:
        for target in list_items(goal)[0]:
            load_file(db, _resolve(target, folder, location), location, main=False)
    else:
        raise DoorlogError(f"Unsupported directive :- {goal}", location)


def _use_module(db: ClauseDB, spec: Term_, folder: Path | None, location) -> None:
    if type(spec) is Term and spec.functor == "library" and spec.arity == 1:
        name = str(spec.args[0]).strip("'")
        path = LIBRARY / f"{name}.pl"
        if not path.exists():
            raise DoorlogError(f"Unknown library '{name}'", location)
        load_file(db, path, location, main=False)
    else:
        load_file(db, _resolve(spec, folder, location), location, main=False)


def _resolve(target: Term_, folder: Path | None, location) -> Path:
    name = target.value if hasattr(target, "value") else getattr(target, "functor", None)
    if not isinstance(name, str):
        raise DoorlogError(f"Not a file name: {target}", location)
    path = Path(name)
    if not path.is_absolute():
        path = (folder or Path.cwd()) / path
    if not path.exists() and path.suffix != ".pl":
        path = path.with_name(path.name + ".pl")
    return path


def read_source(path: Path, location: Location | None = None) -> str:
    """A program file's text, with a clear error for missing or non-UTF-8 files."""
    try:
        return path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InvalidFileError(f"No such file: '{path}'", location) from None
    except UnicodeDecodeError as err:
        raise InvalidFileError(
            f"File '{path}' is not UTF-8 text (byte {err.start})", location) from None
    except OSError as err:
        raise InvalidFileError(f"Cannot read '{path}': {err.strerror}", location) from None
