"""Loading a program's Python module: ``:- use_module('mylib.py').``

The module is executed afresh for each clause database that loads it (it is
not kept in ``sys.modules``), so its state belongs to that program; its
exports (see ``doorlog.extern``) become ``db.externs``.  While it executes,
``problog``, ``problog.extern`` and ``problog.logic`` name doorlog's
``doorlog.extern``, so modules written for ProbLog load unchanged and without
ProbLog; the previous entries of ``sys.modules`` are put back afterwards.

Every fault is an ``ExternError`` located in the module's file: a syntax
error at its line and column, a failing import or top-level statement, a
malformed export, or an exception in a call (at the innermost line of the
module in the traceback, with the call that made it).  Python's own
exceptions never reach the user as tracebacks.
"""

from __future__ import annotations

import importlib.util
import sys
import types
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import doorlog.extern as extern
from doorlog.errors import ExternError, Location
from doorlog.grounding.builtins import BUILTINS, CONTROL
from doorlog.grounding.clausedb import ClauseDB
from doorlog.terms import Term, format_brief

SHIMMED = ("problog", "problog.extern", "problog.logic")
"""The modules a user's module may import for ProbLog's extern interface."""


def load_module(db: ClauseDB, path: Path, location: Location | None) -> None:
    """Execute the module at ``path`` and add its exports to ``db``."""
    module = _execute(path, location)
    report = _reporter(path)
    for export in module.__dict__.get(extern.EXPORTS, []):
        key = export.key
        where = Location(_first_line(export.function), 1, str(path))
        if key in BUILTINS or key in CONTROL:
            raise ExternError(f"{path.name} exports {key[0]}/{key[1]}, which is a builtin",
                              where)
        if key in db.externs:
            raise ExternError(f"{path.name} exports {key[0]}/{key[1]}, which is already "
                              "defined in Python", where)
        db.externs[key] = extern.export_builtin(export, report)


def _execute(path: Path, location: Location | None) -> types.ModuleType:
    name = f"_doorlog_module_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ExternError(f"Cannot load {path} as a Python module", location)
    module = importlib.util.module_from_spec(spec)
    try:
        with _problog_names(), _registered(name, module):
            spec.loader.exec_module(module)
    except SyntaxError as error:
        raise ExternError(f"Python module {path.name} does not compile: {error.msg}",
                          Location(error.lineno or 1, error.offset or 1, str(path))) from None
    except ImportError as error:
        hint = (" (doorlog offers ProbLog's problog.extern and problog.logic only)"
                if (error.name or "").startswith("problog") else "")
        raise ExternError(f"Python module {path.name} cannot import {error.name or ''}: "
                          f"{error}{hint}", _where(error, path, location)) from None
    except extern.ExportError as error:
        raise ExternError(f"Python module {path.name}: {error.base_message}",
                          _where(error, path, location)) from None
    except Exception as error:
        raise ExternError(f"Python module {path.name} failed while loading: "
                          f"{type(error).__name__}: {error}",
                          _where(error, path, location)) from None
    return module


@contextmanager
def _problog_names() -> Iterator[None]:
    """``problog.extern`` and ``problog.logic`` are ``doorlog.extern`` meanwhile."""
    saved = {name: sys.modules.get(name) for name in SHIMMED}
    package = types.ModuleType("problog", "doorlog's stand-in for ProbLog's extern interface")
    package.__path__ = []  # a package, whose other submodules do not exist
    package.extern = package.logic = extern  # type: ignore[attr-defined]
    sys.modules.update({"problog": package, "problog.extern": extern, "problog.logic": extern})
    try:
        yield
    finally:
        for name, module in saved.items():
            if module is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = module


@contextmanager
def _registered(name: str, module: types.ModuleType) -> Iterator[None]:
    """The module in ``sys.modules`` while it runs (``dataclasses`` looks it up)."""
    sys.modules[name] = module
    try:
        yield
    finally:
        sys.modules.pop(name, None)


def _where(error: BaseException, path: Path, default: Location | None) -> Location | None:
    """The innermost line of the module's file in the error's traceback."""
    line = None
    frame = error.__traceback__
    while frame is not None:
        if Path(frame.tb_frame.f_code.co_filename) == path:
            line = frame.tb_lineno
        frame = frame.tb_next
    return Location(line, 1, str(path)) if line is not None else default


def _first_line(function) -> int:
    code = getattr(function, "__code__", None)
    return code.co_firstlineno if code is not None else 1


def _reporter(path: Path) -> extern.Report:
    def report(export: extern.Export, error: Exception, goal: Term) -> ExternError:
        called = format_brief(goal) + (f" at {goal.location}" if goal.location else "")
        where = _where(error, path, None) or Location(_first_line(export.function), 1,
                                                       str(path))
        what = (error.base_message if isinstance(error, extern.ResultError)
                else f"raised {type(error).__name__}: {error}")
        return ExternError(f"{export.name}/{len(export.modes)} (Python, {path.name}) {what} "
                           f"(called as {called})", where)

    return report
