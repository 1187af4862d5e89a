"""Predicates written in Python, as ProbLog users write them (``problog.extern``).

A module loaded with ``:- use_module('mylib.py').`` exports functions by
decorating them with their arguments' modes, inputs (``+``) before outputs
(``-``), each with a type: ``str`` (an atom or string, given as Python text),
``int``, ``float``, ``list`` (a proper list) or ``term`` (any term)::

    from problog.extern import problog_export, problog_export_nondet

    @problog_export('+int', '+int', '-int')
    def add(a, b):                       # add(2, 3, X) gives X = 5
        return a + b

    @problog_export_nondet('+int', '+int', '-int')
    def in_range(a, b):                  # in_range(1, 4, X): X = 1, 2, 3
        return list(range(a, b))

A deterministic function returns its one output (a tuple for several, any
value for none), a non-deterministic one an iterable of them;
``problog_export_raw`` functions get every argument (None where unbound) and
return tuples of all of them.  Outputs a call gives are checked against the
returned values, as ProbLog does.  Values convert as in ProbLog: a ``list``
input holds numbers as Python numbers, strings as ``str`` and nested lists
as lists (atoms and compound terms stay terms); a ``list`` output turns
``str`` into strings and tuples into ``(a, b)`` terms; a ``str`` output is an
atom.  Terms a function receives are doorlog's (``doorlog.terms``: ``Term``
with ``functor`` and ``args``, ``Number`` and ``String`` with ``value``).

The decorators record the export in the module's own namespace (``EXPORTS``),
not in a global registry: each load of a module is a fresh module object, so
two programs never see each other's exports or state.  What doorlog does not
offer: ``problog_export.database`` (ProbLog's internal database, None here),
the keyword arguments ProbLog passes to functions taking ``**kwargs``
(``engine``, ``database``: none are passed), the ``obj`` type and
``problog_export_class``.

Users' modules import ``problog.extern`` (and ``problog.logic`` for ``Term``,
``Constant``, ``unquote``, ``make_safe``, ``term2list``, ``list2term``); while
doorlog loads a module, those names are this module (see
``doorlog.python_modules``), whether or not ProbLog is installed, because
ProbLog's own decorators would register into ProbLog's database, which
doorlog does not have.  Modules written for doorlog may import
``doorlog.extern`` directly.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from types import MappingProxyType

from doorlog.errors import DoorlogError, ExternError
from doorlog.grounding.builtins import (
    Builtin,
    check_arguments,
    testing_instantiation,
    unified,
)
from doorlog.grounding.unify import Bindings
from doorlog.terms import (
    NIL,
    Number,
    String,
    Term_,
    Var,
    format_atom,
    list_items,
    make_list,
)
from doorlog.terms import Term as _Term
from doorlog.terms import is_ground as _is_ground

EXPORTS = "__doorlog_exports__"
"""The name, in a module's namespace, of the list of its exports."""

TYPES = MappingProxyType({"str": "s", "int": "i", "float": "f", "list": "L", "term": "*"})
"""The argument types, with the mode code a bound argument of that type must pass."""


class ExportError(ExternError, ValueError):
    """A malformed export (an unknown type, an output before an input); the loader
    reports it with the module's file and line.  (A ValueError too, for code
    written against ProbLog's decorators.)"""


class ResultError(ExternError, TypeError):
    """A function returned what its outputs' types cannot take; the call reports it
    with the function's and the goal's location."""


@dataclass(frozen=True)
class Export:
    """One decorated function: its predicate name, argument (direction, type)
    pairs and kind (``det``, ``nondet`` or ``raw``)."""

    name: str
    modes: tuple[tuple[str, str], ...]
    function: Callable
    kind: str

    @property
    def key(self) -> tuple[str, int]:
        return (self.name, len(self.modes))


class problog_export:  # noqa: N801  (ProbLog's name)
    """Export a deterministic function: ``@problog_export('+int', '-int')``."""

    kind = "det"
    database = None
    """ProbLog's internal database; doorlog has none to offer."""

    def __init__(self, *modes: str, functor: str | None = None):
        self.modes = tuple(_mode(m) for m in modes)
        self.functor = functor
        if self.kind != "raw" and "-+" in "".join(d for d, _ in self.modes):
            raise ExportError(f"inputs (+) come before outputs (-): {', '.join(modes)}")

    def __call__(self, function: Callable, funcname: str | None = None,
                 modname: str | None = None) -> Callable:
        namespace = getattr(function, "__globals__", None)
        if namespace is None:
            raise ExportError(f"{function!r} is not a function defined in the module")
        export = Export(funcname or self.functor or function.__name__, self.modes, function,
                        self.kind)
        namespace.setdefault(EXPORTS, []).append(export)
        return function


class problog_export_nondet(problog_export):  # noqa: N801
    """Export a function returning any number of results (an iterable)."""

    kind = "nondet"


class problog_export_raw(problog_export):  # noqa: N801
    """Export a function that gets every argument (None if unbound) and returns
    tuples of all of them."""

    kind = "raw"


def _mode(spec: str) -> tuple[str, str]:
    if not (isinstance(spec, str) and spec[:1] in "+-" and spec[1:] in TYPES):
        raise ExportError(f"not an argument mode: {spec!r} (doorlog reads +/- followed by "
                          f"one of {', '.join(TYPES)})")
    return spec[0], spec[1:]


# --- calling an export ---------------------------------------------------------------------


Report = Callable[[Export, Exception, _Term], Exception]
"""How the loader turns an exception in a call into a located ``ExternError``."""


def export_builtin(export: Export, report: Report) -> Builtin:
    """The builtin ``f(args, goal)`` that calls ``export``'s function.

    The function runs, and its results are converted, before any solution is
    handed on: an exception is reported (``report``) as the call's error.
    """
    types = [t for _, t in export.modes]
    if export.kind == "raw":
        kinds = ["v" + TYPES[t] for t in types]
        inputs = len(types)
    else:
        kinds = [TYPES[t] if d == "+" else "v" + TYPES[t] for d, t in export.modes]
        inputs = sum(1 for d, _ in export.modes if d == "+")

    def call(args: tuple[Term_, ...], goal: _Term) -> Iterator[Bindings]:
        check_arguments(args, kinds, goal)
        given = [None if type(a) is Var else to_python(a, t)
                 for a, t in zip(args[:inputs], types, strict=False)]
        try:
            result = export.function(*given)
            results = [result] if export.kind == "det" else list(result)
            outputs = args if export.kind == "raw" else args[inputs:]
            solutions = [_outputs(r, outputs, types[len(types) - len(outputs):], export)
                         for r in results]
        except ResultError as error:
            raise report(export, error, goal) from None
        except DoorlogError:
            raise
        except Exception as error:
            raise report(export, error, goal) from None
        return (b for pairs in solutions for b in unified(*pairs))

    # A term or list argument may be inspected for its variables by Python.
    if export.kind == "raw" or any(t in ("term", "list") for _, t in export.modes):
        return testing_instantiation(call)
    return call


def _outputs(result: object, args: tuple[Term_, ...], types: list[str],
             export: Export) -> list[tuple[Term_, Term_]]:
    """The (argument, value) pairs a result gives: one value for one output (of a
    deterministic or non-deterministic function), else a tuple of them; a
    deterministic function without outputs may return anything."""
    if export.kind == "det" and not args:
        return []
    if len(args) == 1 and export.kind != "raw":
        values: tuple = (result,)
    elif isinstance(result, tuple | list) and len(result) == len(args):
        values = tuple(result)
    else:
        raise ResultError(f"returned {result!r} where {len(args)} values (a tuple) are due")
    return [(arg, to_term(value, kind))
            for arg, value, kind in zip(args, values, types, strict=True)]


def to_python(term: Term_, kind: str) -> object:
    """An input argument as the function gets it (its mode is checked)."""
    if kind == "str":
        return term.functor if type(term) is _Term else term.value
    if kind in ("int", "float"):
        return term.value
    if kind == "list":
        return [_python_value(item) for item in list_items(term)[0]]
    return term


def _python_value(term: Term_) -> object:
    """ProbLog's reading of a list element: numbers and strings as Python values,
    lists as lists and ``(a, b)`` as tuples; other terms as they are."""
    if type(term) in (Number, String):
        return term.value
    if type(term) is _Term and term.functor == "." and len(term.args) == 2:
        items, tail = list_items(term)
        return [_python_value(i) for i in items] + ([] if tail == NIL else [_python_value(tail)])
    if type(term) is _Term and term.functor == "," and len(term.args) == 2:
        return tuple(_python_value(a) for a in term.args)
    if term == NIL:
        return []
    return term


def to_term(value: object, kind: str) -> Term_:
    """A function's output as a term of its declared type."""
    if kind == "str" and isinstance(value, str):
        return atom_named(value)
    if kind == "int" and isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return Number(int(value))
    if kind == "float" and isinstance(value, numbers.Real) and not isinstance(value, bool):
        return Number(float(value))
    if kind == "list" and isinstance(value, list | tuple):
        return make_list([python_term(v) for v in value])
    if kind == "term":
        return atom_named(value) if isinstance(value, str) else python_term(value)
    raise ResultError(f"returned {value!r} for an argument of type {kind}")


def python_term(value: object) -> Term_:
    """ProbLog's translation of a Python value: numbers, ``str`` as a string, lists,
    tuples as ``(a, b)``; terms as they are."""
    if type(value) in (_Term, Var, Number, String):
        return value
    if isinstance(value, bool):
        raise ResultError(f"gave {value!r}, which has no term")
    if isinstance(value, numbers.Integral):
        return Number(int(value))
    if isinstance(value, numbers.Real):
        return Number(float(value))
    if isinstance(value, str):
        return String(value)
    if isinstance(value, list):
        return make_list([python_term(v) for v in value])
    if isinstance(value, tuple):
        if not value:
            return _Term("()")
        result = python_term(value[-1])
        for item in reversed(value[:-1]):
            result = _Term(",", (python_term(item), result))
        return result
    raise ResultError(f"gave {value!r}, which has no term")


def atom_named(name: str) -> _Term:
    """The atom a ProbLog functor string names: ``"'a b'"`` (a quoted spelling, as
    ``make_safe`` gives) is the atom ``a b``, any other text the atom of that text."""
    if len(name) >= 2 and name[0] == name[-1] == "'":
        from doorlog.parser import ParseError, parse_term

        try:
            read = parse_term(name)
        except ParseError:
            read = None
        if type(read) is _Term and not read.args:
            return read
    return _Term(name)


# --- ProbLog's problog.logic names, for users' modules --------------------------------


class _TermType(type):
    """``Term(functor, *args)`` builds a doorlog term; ``isinstance(x, Term)`` holds
    for every doorlog term, as every ProbLog term is a ``Term``."""

    def __call__(cls, functor: object, *args: object, **_ignored: object) -> _Term:
        name = atom_named(str(functor))
        return _Term(name.functor, tuple(map(python_term, args)), name.quoted)

    def __instancecheck__(cls, instance: object) -> bool:
        return type(instance) in (_Term, Var, Number, String)


class Term(metaclass=_TermType):
    """ProbLog's ``problog.logic.Term``, making doorlog terms."""


class _ConstantType(type):
    def __call__(cls, value: object, **_ignored: object) -> Term_:
        if isinstance(value, str):
            return String(value[1:-1] if len(value) >= 2 and value[0] == value[-1] == '"'
                          else value)
        return python_term(value)

    def __instancecheck__(cls, instance: object) -> bool:
        return type(instance) in (Number, String)


class Constant(metaclass=_ConstantType):
    """ProbLog's ``problog.logic.Constant``: a number, or a string for text."""


def unquote(text: str) -> str:
    """ProbLog's ``unquote``: the text without surrounding single quotes."""
    return text.strip("'")


def make_safe(text: str) -> str:
    """ProbLog's ``make_safe``: the text as an atom is written (quoted if needed)."""
    return format_atom(text)


def term2list(term: Term_, deep: bool = True) -> list:
    """The elements of a proper list (read as ProbLog reads them, with ``deep``)."""
    items, tail = list_items(term)
    if tail != NIL:
        raise ValueError("Expected fixed list.")
    return [_python_value(i) for i in items] if deep else items


def list2term(values: Iterable) -> Term_:
    """A list term of the Python values (``python_term`` each)."""
    return make_list([python_term(v) for v in values])


def is_ground(*terms: Term_) -> bool:
    return all(map(_is_ground, terms))


__all__ = ["EXPORTS", "Constant", "Export", "ExportError", "ResultError", "Term", "export_builtin",
           "is_ground", "list2term", "make_safe", "problog_export", "problog_export_nondet",
           "problog_export_raw", "python_term", "term2list", "to_term", "unquote"]
