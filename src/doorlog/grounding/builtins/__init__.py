"""The deterministic builtin predicates, and ``BUILTINS``, the registry the engine consults.

This module holds the registry and what every builtin shares (argument modes,
``unified``); the builtins themselves live in its modules by subject:
``terms`` (unification, comparison, type tests, term construction),
``numbers``, ``lists``, ``atoms`` (atoms and strings as text) and ``system``
(printing, ``error/N``, ``cmd_args/1``).

A builtin is ``f(args, goal) -> Iterable[Bindings]``: ``args`` are the goal's
arguments with the caller's bindings applied (they may hold unbound variables),
and each solution is a fresh dict binding variables of ``args``; yielding
nothing is failure.  Control and meta predicates (``,`` ``;`` ``\\+`` ``call/N``
``findall/3`` ...) belong to the engine; ``is/2`` and the numeric comparisons
live in ``arithmetic``.  Behaviour follows ProbLog's ``engine_builtin.py``,
including its argument modes (see ``check_mode``).  Output arguments unify as
``=/2`` does, so ``'plain'`` matches ``plain`` there; ``==/2`` and the
standard order keep them apart.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, KeysView, Mapping, Sequence
from types import MappingProxyType

from doorlog.errors import CallModeError, InvalidArgumentType, Location
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.unify import Bindings, unify
from doorlog.terms import (
    NIL,
    Number,
    String,
    Term,
    Term_,
    Var,
    format_term,
    is_ground,
    list_items,
)

Args = tuple[Term_, ...]
Builtin = Callable[[Args, Term], Iterable[Bindings]]
_BUILTINS: dict[tuple[str, int], Builtin] = {}
BUILTINS: Mapping[tuple[str, int], Builtin] = MappingProxyType(_BUILTINS)
"""The registry, read-only: only ``builtin`` adds to it, as this package's modules
are imported."""
CONTROL: Mapping[tuple[str, int], bool] = MappingProxyType({
    (",", 2): False, (";", 2): False, ("true", 0): False, ("fail", 0): False,
    ("false", 0): False, ("->", 2): True, ("\\+", 1): True, ("not", 1): True,
    ("findall", 3): True, ("forall", 2): True, ("all", 3): True, ("all_or_none", 3): True,
    ("subquery", 2): True, ("subquery", 3): True, ("subquery", 5): True,
    **{("try_call", arity): True for arity in range(1, 9)}})
"""The control and meta predicates, which the engine runs itself, each with
whether it tests instantiation: a negation, an if-then-else condition or a
findall/3 goal with unbound variables answers otherwise than its instances."""
_INSTANTIATION_TESTS: dict[tuple[str, int], None] = {}
INSTANTIATION_TESTS: KeysView[tuple[str, int]] = _INSTANTIATION_TESTS.keys()
"""The builtins whose success depends on how instantiated their arguments are,
not only on what they unify with (``var/1``, ``==/2``, ``\\=/2``, the standard
order): see :mod:`doorlog.grounding.analysis`."""


_DATABASE_BUILTINS: dict[tuple[str, int], Callable[[ClauseDB, Args, Term],
                                                   Iterable[Bindings]]] = {}  # DatabaseBuiltin
DATABASE_BUILTINS = MappingProxyType(_DATABASE_BUILTINS)
"""Builtins that read the program itself (``clause/2``): ``f(db, args, goal)``."""


def builtin_for(goal: Term, db: ClauseDB) -> Builtin | None:
    """The builtin a goal calls: doorlog's own (for unquoted names, those that read
    the program bound to ``db``), else one the program's Python modules define
    (``ClauseDB.externs``), else None."""
    if not goal.quoted:
        signature = (goal.functor, len(goal.args))
        found = _BUILTINS.get(signature)
        if found is not None:
            return found
        reading = _DATABASE_BUILTINS.get(signature)
        if reading is not None:
            return lambda args, goal: reading(db, args, goal)
    return db.externs.get(goal.key) if db.externs else None


DatabaseBuiltin = Callable[[ClauseDB, Args, Term], Iterable[Bindings]]


def database_builtin(name: str, arity: int) -> Callable[[DatabaseBuiltin], DatabaseBuiltin]:
    """Register the decorated ``f(db, args, goal)`` as a builtin that reads the program."""

    def register(function: DatabaseBuiltin) -> DatabaseBuiltin:
        _DATABASE_BUILTINS[(name, arity)] = function
        return function

    return register


def testing_instantiation(function: Builtin) -> Builtin:
    """Mark a builtin that lives outside ``BUILTINS`` (a library's or a Python
    module's, in ``ClauseDB.externs``) as testing instantiation, as the
    ``tests_instantiation`` of ``builtin`` does for ``BUILTINS``."""
    function.tests_instantiation = True  # type: ignore[attr-defined]
    return function


def tests_instantiation(function: Builtin) -> bool:
    """Whether an extern was marked by ``testing_instantiation``."""
    return getattr(function, "tests_instantiation", False)


def builtin(name: str, arity: int,
            tests_instantiation: bool = False) -> Callable[[Builtin], Builtin]:
    """Register the decorated function as the builtin ``name/arity``."""

    def register(function: Builtin) -> Builtin:
        _BUILTINS[(name, arity)] = function
        if tests_instantiation:
            _INSTANTIATION_TESTS[(name, arity)] = None
        return function

    return register


# --- argument modes (ProbLog's check_mode) ------------------------------------------


def is_int(t: Term_) -> bool:
    return type(t) is Number and type(t.value) is int


def is_atom(t: Term_) -> bool:
    return type(t) is Term and not t.args


def is_list(t: Term_) -> bool:
    """ProbLog's notion of a list: ``[]``, or cells ending in ``[]`` or a variable."""
    if t == NIL:
        return True
    tail = list_items(t)[1]
    return tail is not t and (type(tail) is Var or tail == NIL)


def is_text(t: Term_) -> bool:
    """An atom, a number or a string: what the text builtins (atom_length/2 ...) read."""
    return is_atom(t) or type(t) is Number or type(t) is String


# code -> (name in messages, test); ProbLog's 'I' is the same as 'i' here, and
# 't' (text) is doorlog's own, for the builtins on atoms and strings.
_MODES: dict[str, tuple[str, Callable[[Term_], bool]]] = {
    "i": ("integer", is_int),
    "f": ("float", lambda t: type(t) is Number and type(t.value) is float),
    "s": ("string", lambda t: is_atom(t) or type(t) is String),
    "t": ("text", is_text),
    "c": ("callable", lambda t: type(t) is Term),
    "v": ("var", lambda t: type(t) is Var),
    "n": ("nonvar", lambda t: type(t) is not Var),
    "a": ("atom", is_atom),
    "N": ("number", lambda t: type(t) is Number),
    "L": ("fixed_list", lambda t: list_items(t)[1] == NIL),
    "l": ("list", is_list),
    "<": ("compare", lambda t: is_atom(t) and t.functor in ("<", "=", ">")),
    "g": ("ground", is_ground),
    "*": ("any", lambda t: True),
}


def _could_fit(t: Term_, code: str) -> bool:
    """Whether some instance of ``t`` passes the test ``code`` (for error classes)."""
    if code in "*g" or _MODES[code][1](t):
        return True
    if code == "v":
        return False
    if code in "Ll":
        return type(list_items(t)[1]) is Var
    return type(t) is Var


def check_mode(args: Args, modes: list[str], goal: Term) -> int:
    """The index of the first mode (a string of ``_MODES`` codes) that ``args`` fit.

    As in ProbLog, a call that fits no mode is an error, not a failure; it is a
    ``CallModeError`` when more instantiation could make it fit (``length(L, N)``)
    and an ``InvalidArgumentType`` when nothing could (``length(foo, N)``).  The
    message is ProbLog's: ``Invalid argument types for call to 'length/2': ...``.
    """
    for index, mode in enumerate(modes):
        if all(_MODES[code][1](arg) for arg, code in zip(args, mode, strict=True)):
            return index
    fixable = any(all(_could_fit(a, c) for a, c in zip(args, m, strict=True)) for m in modes)
    expected = ") or (".join(", ".join(_MODES[c][0] for c in m) for m in modes)
    raise _mode_error(args, expected, fixable, goal)


def _mode_error(args: Args, expected: str, fixable: bool, goal: Term) -> CallModeError:
    return (CallModeError if fixable else InvalidArgumentType)(
        f"Invalid argument types for call to '{goal.signature}': "
        f"arguments: ({', '.join(map(format_term, args))}), expected: ({expected})",
        goal.location,
    )


def check_arguments(args: Args, kinds: Sequence[str], goal: Term) -> None:
    """Check each argument on its own: it passes one of the codes of its ``kind``.

    For builtins whose arguments vary independently (``sub_atom/5``: each of
    B, L, A unbound or an integer), where listing every combination as a mode
    of ``check_mode`` would make an unreadable message.
    """
    if all(any(_MODES[c][1](a) for c in kind) for a, kind in zip(args, kinds, strict=True)):
        return
    fixable = all(any(_could_fit(a, c) for c in kind) for a, kind in zip(args, kinds, strict=True))
    expected = ", ".join(" or ".join(_MODES[c][0] for c in kind) for kind in kinds)
    raise _mode_error(args, expected, fixable, goal)


def argument_error(goal: Term, why: str, error: type = CallModeError) -> Exception:
    return error(f"Invalid argument for call to '{goal.signature}': {why}", goal.location)


def unified(*pairs: tuple[Term_, Term_]) -> Iterator[Bindings]:
    """One solution if every pair unifies (as ``=/2`` does), none otherwise."""
    bindings: Bindings = {}
    if all(unify(x, y, bindings, lenient_quotes=True) for x, y in pairs):
        yield bindings


def succeed_if(condition: bool) -> Iterator[Bindings]:
    if condition:
        yield {}


# --- goals in call position ------------------------------------------------------


def is_call(goal: Term) -> bool:
    """Whether a goal calls its first argument: ``call/N``; ``once/1`` and
    ``call_nc/N``, which ProbLog defines as ``call`` (``once/1`` does not commit
    to a first answer there, and doorlog's tables, which never change answers,
    have no cache for ``call_nc`` to bypass)."""
    name = goal.functor
    return bool(goal.args) and (
        name == "call" or name == "call_nc" or (name == "once" and len(goal.args) == 1))


def callable_goal(goal: Term_, location: Location | None) -> Term:
    """The goal to run for a term in call position (``call/N`` unwrapped)."""
    while True:
        if type(goal) is Var:
            raise CallModeError("Cannot call an unbound goal", location)
        if type(goal) is not Term:
            raise InvalidArgumentType(f"Cannot call a non-callable term: {goal}", location)
        if not is_call(goal):
            return goal
        goal = _add_args(goal)


def _add_args(goal: Term) -> Term:
    """``call(G, A1, ...)`` as the goal G with the extra arguments appended."""
    target, extra = goal.args[0], goal.args[1:]
    if type(target) is Var:
        raise CallModeError("call/N with an unbound goal", goal.location)
    if type(target) is Number or type(target) is not Term:
        raise InvalidArgumentType(f"call/N on a non-callable term: {target}", goal.location)
    return Term(target.functor, target.args + extra, target.quoted,
                target.location or goal.location)



from doorlog.grounding.builtins import (  # noqa: E402  (each registers its builtins)
    atoms,
    database,
    lists,
    numbers,
    system,
    terms,
)

__all__ = ["BUILTINS", "CONTROL", "DATABASE_BUILTINS", "INSTANTIATION_TESTS", "atoms",
           "builtin", "builtin_for", "callable_goal", "check_arguments", "check_mode",
           "database", "database_builtin", "is_call", "lists", "numbers", "system", "terms",
           "testing_instantiation", "tests_instantiation", "unified"]
