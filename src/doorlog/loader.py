"""Loading programs: source files and texts into a clause database.

The loader is where text meets the clause database: it parses, runs the load
directives (``:- use_module(library(lists)).``, ``:- consult(file).``,
``:- [file].``) and hands every other clause to ``clausedb.add_clause``.
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

from doorlog.errors import DoorlogError, InvalidFileError, Location
from doorlog.grounding import libraries
from doorlog.grounding.analysis import called_predicates
from doorlog.grounding.builtins import BUILTINS, CONTROL
from doorlog.grounding.clausedb import ClauseDB, add_clause
from doorlog.grounding.sld import Solver
from doorlog.grounding.tables import GroundingLimits
from doorlog.parser import parse_program
from doorlog.terms import NIL, TRUE, Number, Term, Term_, format_brief, list_items

LIBRARY = Path(__file__).resolve().parent / "library"
NECKS = (":-", "<-")
"""What separates a rule's head from its body: ProbLog also reads ``h <- b``."""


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
    if path.suffix == ".py":  # never read as Prolog
        raise InvalidFileError(f"'{path.name}' is a Python module: load it with "
                               f"use_module('{path.name}')", location)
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
        if term.functor == ":" and term.arity == 2 and _is_clause(term.args[1]):
            term = scoped_clause(term.args[0], term.args[1])
        if term.functor == ":-" and term.arity == 1:
            _directive(db, term.args[0], folder, term.location)
        elif term.functor in NECKS and term.arity == 2:
            add_clause(db, term.args[0], term.args[1], term.location)
        else:
            add_clause(db, term, TRUE, term.location)


def _is_clause(term: Term_) -> bool:
    """A rule, a probabilistic fact or an annotated disjunction (not a plain atom)."""
    return type(term) is Term and term.arity == 2 and (
        term.functor in NECKS or term.functor == "::"
        or (term.functor == ";" and _is_clause(term.args[0])))


def scoped_clause(scope: Term_, clause: Term) -> Term:
    """``scope:(Clause)`` as clauses of the scope: ``scope1:(p :- q, X > 1)`` is
    ``scope1:p :- scope1:q, X > 1``.  Heads and the calls of the body are put in
    the scope (through conjunctions, disjunctions, negations and if-then-elses);
    builtins and goals already scoped stay as they are.  (ProbLog 2.3 reads this
    form but answers 0 for it: see the README's differences.)"""
    if clause.functor in NECKS:
        head, body = clause.args
        return Term(":-", (_scoped_head(scope, head), _scoped_body(scope, body)),
                    location=clause.location)
    return _scoped_head(scope, clause)


def _scoped_head(scope: Term_, head: Term_) -> Term_:
    if type(head) is Term and head.arity == 2 and head.functor in ("::", ";"):
        left, right = head.args
        if head.functor == "::":
            return Term("::", (left, _scoped_head(scope, right)), location=head.location)
        return Term(";", (_scoped_head(scope, left), _scoped_head(scope, right)),
                    location=head.location)
    return Term(":", (scope, head), location=getattr(head, "location", None))


def _scoped_body(scope: Term_, body: Term_) -> Term_:
    if type(body) is not Term:
        return body
    signature = (body.functor, body.arity)
    if signature in ((",", 2), (";", 2), ("->", 2), ("\\+", 1), ("not", 1)):
        return Term(body.functor, tuple(_scoped_body(scope, a) for a in body.args),
                    location=body.location)
    if signature in CONTROL or signature in BUILTINS or signature == (":", 2):
        return body
    return Term(":", (scope, body), location=body.location)


def _consult_into_scope(db: ClauseDB, goal: Term, folder: Path | None, location) -> None:
    """``:- Scope:consult(File).``: the file's clauses, each put in the scope."""
    scope, inner = goal.args
    if not (type(inner) is Term and inner.functor == "consult" and inner.arity == 1):
        raise DoorlogError(f"Unsupported directive :- {format_brief(goal)} (in a scope, "
                           f"doorlog runs consult/1)", location)
    path = _resolve(inner.args[0], folder, location)
    clauses = parse_program(read_source(path, location), str(path))
    scoped = [term if type(term) is Term and term.functor == ":-" and term.arity == 1
              else scoped_clause(scope, term) if _is_clause(term)
              else Term(":", (scope, term), location=term.location) for term in clauses]
    load_clauses(db, scoped, path.parent)


def _directive(db: ClauseDB, goal: Term_, folder: Path | None, location) -> None:
    run = DIRECTIVES.get((goal.functor, goal.arity)) if type(goal) is Term else None
    if run is not None:
        run(db, goal, folder, location)
    elif not _run_goal(db, goal):
        raise DoorlogError(f"Unsupported directive :- {format_brief(goal)} (doorlog runs "
                           f"{', '.join(f'{n}/{a}' for n, a in DIRECTIVES)}, and goals of "
                           "builtins and Python predicates)", location)


def _run_goal(db: ClauseDB, goal: Term_) -> bool:
    """Run a directive that calls builtins and Python predicates only, as ProbLog
    runs a directive (every solution; failing is no error): ``:- csv_load(F, p).``,
    ``:- writeln(hello).``.  False, and nothing run, for any other directive."""
    called = list(called_predicates(goal, through_control=True))
    if not all(key in BUILTINS or key in CONTROL or key in db.externs for key in called):
        return False
    Solver(db, GroundingLimits()).solutions(goal)
    return True


def _consult(db: ClauseDB, goal: Term, folder: Path | None, location) -> None:
    targets = list_items(goal)[0] if goal.functor == "." else (
        list_items(goal.args[0])[0] or [goal.args[0]])
    for target in targets:
        load_file(db, _resolve(target, folder, location), location, main=False)


def _unknown(db: ClauseDB, goal: Term, folder: Path | None, location) -> None:
    """``:- unknown(fail).``: a call of an undefined predicate fails (``error``: raises)."""
    mode = goal.args[0]
    if not (type(mode) is Term and mode.functor in ("fail", "error") and not mode.args):
        raise DoorlogError(f"unknown/1 takes fail or error, not {format_brief(mode)}",
                           location)
    db.unknown_fails = mode.functor == "fail"


def _dynamic(db: ClauseDB, goal: Term, folder: Path | None, location) -> None:
    """``:- dynamic p/1, q/2.``: the predicates exist (calls fail) while without clauses."""
    stack = [goal.args[0]]
    while stack:
        spec = stack.pop()
        if type(spec) is Term and spec.functor in (",", ".") and spec.arity == 2:
            stack.extend(spec.args)
        elif (type(spec) is Term and spec.functor == "/" and spec.arity == 2
              and type(spec.args[0]) is Term and not spec.args[0].args
              and type(spec.args[1]) is Number and type(spec.args[1].value) is int):
            db.declare(spec.args[0], spec.args[1].value)
        elif spec != NIL:
            raise DoorlogError(f"dynamic/1 takes Name/Arity, not {format_brief(spec)}",
                               location)


def _ignored(db: ClauseDB, goal: Term, folder: Path | None, location) -> None:
    """Declarations that change nothing for doorlog (``discontiguous/1``, and
    ``module/2``: doorlog has one name space, as ProbLog outside scopes)."""


def _use_module_importing(db: ClauseDB, goal: Term, folder: Path | None, location) -> None:
    """``:- use_module(library(lists), [append/3]).``: as ProbLog outside a scope,
    the whole module is loaded; the import list (``[P/N, ...]`` or
    ``except([...])``) must be one."""
    imports = goal.args[1]
    if type(imports) is Term and imports.functor == "except" and imports.arity == 1:
        imports = imports.args[0]
    if list_items(imports)[1] != NIL:
        raise DoorlogError(f"use_module/2 takes a list of imports, not "
                           f"{format_brief(goal.args[1])}", location)
    _use_module(db, goal.args[0], folder, location)


DIRECTIVES = MappingProxyType({
    ("use_module", 1): lambda db, goal, folder, where: _use_module(db, goal.args[0], folder,
                                                                   where),
    ("use_module", 2): _use_module_importing, ("module", 2): _ignored,
    ("consult", 1): _consult, (".", 2): _consult, ("unknown", 1): _unknown,
    ("dynamic", 1): _dynamic, ("discontiguous", 1): _ignored, (":", 2): _consult_into_scope,
})
"""The directives (``:- goal.``) doorlog runs as it loads a program."""


def _use_module(db: ClauseDB, spec: Term_, folder: Path | None, location) -> None:
    if not (type(spec) is Term and spec.functor == "library" and spec.arity == 1):
        path = _resolve(spec, folder, location, (".pl", ".py"))
        if path.suffix == ".py":
            _load_python(db, path, location)
        else:
            load_file(db, path, location, main=False)
        return
    name = str(spec.args[0]).strip("'")
    path = LIBRARY / f"{name}.pl"
    if _exists(path):
        load_file(db, path, location, main=False)
    elif name in libraries.PYTHON_LIBRARIES:
        libraries.install(name, db, folder)
    else:
        known = ", ".join(sorted({p.stem for p in LIBRARY.glob("*.pl")}
                                 | set(libraries.PYTHON_LIBRARIES)))
        raise DoorlogError(f"Unknown library {format_brief(spec.args[0], 40)}; the "
                           f"libraries are {known}", location)


def _load_python(db: ClauseDB, path: Path, location) -> None:
    """A program's Python module, once per clause database (``doorlog.python_modules``)."""
    path = path.resolve()
    if path in db.loaded:
        return
    if not path.is_file():
        raise InvalidFileError(f"No such file: '{path}'", location)
    from doorlog.python_modules import load_module

    db.loaded.add(path)
    load_module(db, path, location)


def _resolve(target: Term_, folder: Path | None, location,
             suffixes: tuple[str, ...] = (".pl",)) -> Path:
    name = target.value if hasattr(target, "value") else getattr(target, "functor", None)
    if not isinstance(name, str):
        raise DoorlogError(f"Not a file name: {target}", location)
    if "\0" in name:
        raise InvalidFileError(f"Not a file name: {target}", location)
    path = Path(name)
    if not path.is_absolute():
        path = (folder or Path.cwd()) / path
    if _exists(path) or path.suffix in suffixes:
        return path
    found = [p for p in (path.with_name(path.name + s) for s in suffixes) if _exists(p)]
    return found[0] if found else path.with_name(path.name + suffixes[0])


def _exists(path: Path) -> bool:
    """Whether a file exists; a name the system cannot take (too long) does not."""
    try:
        return path.exists()
    except (OSError, ValueError):
        return False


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
