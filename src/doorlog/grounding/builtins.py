"""The deterministic builtin predicates, and ``BUILTINS``, the registry the engine consults.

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

from collections.abc import Callable, Iterable, Iterator

from doorlog.errors import CallModeError, InvalidArgumentType
from doorlog.grounding import arithmetic
from doorlog.grounding.standard_order import compare_terms, sort_terms
from doorlog.grounding.unify import Bindings, rename, unify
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
    make_list,
)

Args = tuple[Term_, ...]
Builtin = Callable[[Args, Term], Iterable[Bindings]]
BUILTINS: dict[tuple[str, int], Builtin] = {}


def builtin(name: str, arity: int) -> Callable[[Builtin], Builtin]:
    """Register the decorated function as the builtin ``name/arity``."""

    def register(function: Builtin) -> Builtin:
        BUILTINS[(name, arity)] = function
        return function

    return register


# --- argument modes (ProbLog's check_mode) ------------------------------------------


def _is_int(t: Term_) -> bool:
    return type(t) is Number and type(t.value) is int


def _is_atom(t: Term_) -> bool:
    return type(t) is Term and not t.args


def _is_list(t: Term_) -> bool:
    """ProbLog's notion of a list: ``[]``, or cells ending in ``[]`` or a variable."""
    if t == NIL:
        return True
    tail = list_items(t)[1]
    return tail is not t and (type(tail) is Var or tail == NIL)


# code -> (name in messages, test); ProbLog's 'I' is the same as 'i' here.
_MODES: dict[str, tuple[str, Callable[[Term_], bool]]] = {
    "i": ("integer", _is_int),
    "v": ("var", lambda t: type(t) is Var),
    "n": ("nonvar", lambda t: type(t) is not Var),
    "a": ("atom", _is_atom),
    "N": ("number", lambda t: type(t) is Number),
    "L": ("fixed_list", lambda t: list_items(t)[1] == NIL),
    "l": ("list", _is_list),
    "<": ("compare", lambda t: _is_atom(t) and t.functor in ("<", "=", ">")),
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
    error = CallModeError if fixable else InvalidArgumentType
    raise error(
        f"Invalid argument types for call to '{goal.signature}': "
        f"arguments: ({', '.join(map(format_term, args))}), expected: ({expected})",
        goal.location,
    )


def _argument_error(goal: Term, why: str, error: type = CallModeError) -> Exception:
    return error(f"Invalid argument for call to '{goal.signature}': {why}", goal.location)


def unified(*pairs: tuple[Term_, Term_]) -> Iterator[Bindings]:
    """One solution if every pair unifies (as ``=/2`` does), none otherwise."""
    bindings: Bindings = {}
    if all(unify(x, y, bindings, lenient_quotes=True) for x, y in pairs):
        yield bindings


def _succeed_if(condition: bool) -> Iterator[Bindings]:
    if condition:
        yield {}


# --- unification and comparison -----------------------------------------------------


BUILTINS[("=", 2)] = lambda args, goal: unified((args[0], args[1]))
BUILTINS[("\\=", 2)] = lambda args, goal: _succeed_if(
    not unify(args[0], args[1], {}, lenient_quotes=True)
)
BUILTINS[("==", 2)] = lambda args, goal: _succeed_if(args[0] == args[1])
BUILTINS[("\\==", 2)] = lambda args, goal: _succeed_if(args[0] != args[1])


def _order_test(test: Callable[[int], bool]) -> Builtin:
    return lambda args, goal: _succeed_if(test(compare_terms(args[0], args[1])))


BUILTINS[("@<", 2)] = _order_test(lambda c: c < 0)
BUILTINS[("@>", 2)] = _order_test(lambda c: c > 0)
BUILTINS[("@=<", 2)] = _order_test(lambda c: c <= 0)
BUILTINS[("@>=", 2)] = _order_test(lambda c: c >= 0)


@builtin("compare", 3)
def compare(args: Args, goal: Term) -> Iterator[Bindings]:
    """``compare(Order, A, B)``; Order must be unbound or one of ``<`` ``=`` ``>``."""
    order, a, b = args
    check_mode(args, ["<**", "v**"], goal)
    symbol = {-1: "<", 0: "=", 1: ">"}[compare_terms(a, b)]
    if type(order) is Var:
        return unified((order, Term(symbol)))
    return _succeed_if(order.functor == symbol)


BUILTINS.update(arithmetic.ARITHMETIC_BUILTINS)  # is/2 and =:= =\\= < > =< >=


# --- type tests (ProbLog's definitions) ----------------------------------------------


def _type_test(test: Callable[[Term_], bool]) -> Builtin:
    return lambda args, goal: _succeed_if(test(args[0]))


def _is_primitive(t: Term_) -> bool:
    """Nonvar and not compound: ProbLog's ``_is_atomic``, which counts strings."""
    return type(t) is not Var and not (type(t) is Term and t.args)


_TYPE_TESTS: dict[str, Callable[[Term_], bool]] = {
    "var": lambda t: type(t) is Var,
    "nonvar": lambda t: type(t) is not Var,
    "atom": _is_atom,
    "number": lambda t: type(t) is Number,
    "integer": _is_int,
    "float": lambda t: type(t) is Number and type(t.value) is float,
    # ProbLog's atomic/1 is "atom or number": strings are not atomic there.
    "atomic": lambda t: _is_atom(t) or type(t) is Number,
    "compound": lambda t: type(t) is Term and bool(t.args),
    "callable": lambda t: type(t) is Term,
    "is_list": _is_list,
    "ground": is_ground,
    "simple": lambda t: type(t) is Var or _is_primitive(t),
    "primitive": _is_primitive,
    "rational": lambda t: False,
}
for _name, _test in _TYPE_TESTS.items():
    BUILTINS[(_name, 1)] = _type_test(_test)


# --- term construction and inspection ---------------------------------------------


def _name_atom(term: Term_) -> Term_:
    """The name of a term as an atom (keeping its quotes); atomic terms name themselves."""
    return Term(term.functor, (), term.quoted) if type(term) is Term else term


@builtin("=..", 2)
def univ(args: Args, goal: Term) -> Iterator[Bindings]:
    """``T =.. L``; as in ProbLog, ``X =.. [T]`` gives ``X = T`` for any T."""
    term, parts = args
    if check_mode(args, ["vL", "nv", "nl"], goal) > 0:
        rest = term.args if type(term) is Term else ()
        return unified((parts, make_list([_name_atom(term), *rest])))
    items, _ = list_items(parts)
    if not items:
        raise _argument_error(goal, "non-empty list for arg #2 if arg #1 is a variable")
    if len(items) == 1:
        return unified((term, items[0]))
    if not _is_atom(items[0]):
        raise _argument_error(goal, "atom as first element in list if arg #1 is a variable",
                              CallModeError if type(items[0]) is Var else InvalidArgumentType)
    return unified((term, Term(items[0].functor, tuple(items[1:]), items[0].quoted)))


@builtin("functor", 3)
def functor(args: Args, goal: Term) -> Iterator[Bindings]:
    """``functor(T, Name, Arity)``; building T also accepts a number or string with arity 0."""
    term, name, arity = args
    if type(term) is not Var:
        return unified((name, _name_atom(term)),
                       (arity, Number(len(term.args) if type(term) is Term else 0)))
    if _is_int(arity) and arity.value == 0 and type(name) in (Number, String):
        return unified((term, name))
    check_mode(args, ["vai"], goal)
    if arity.value < 0:
        raise _argument_error(goal, "arity must not be negative", InvalidArgumentType)
    fresh = tuple(Var() for _ in range(arity.value))
    return unified((term, Term(name.functor, fresh, name.quoted)))


@builtin("arg", 3)
def arg(args: Args, goal: Term) -> Iterator[Bindings]:
    """``arg(N, T, A)``; with N unbound it enumerates the arguments (beyond ProbLog)."""
    index, term, value = args
    mode = check_mode(args, ["in*", "vn*"], goal)
    arguments = term.args if type(term) is Term else ()
    if mode == 0:
        if 1 <= index.value <= len(arguments):
            yield from unified((arguments[index.value - 1], value))
        return
    for position, argument in enumerate(arguments, start=1):
        yield from unified((index, Number(position)), (argument, value))


@builtin("copy_term", 2)
def copy_term(args: Args, goal: Term) -> Iterator[Bindings]:
    """A copy with fresh variables (beyond ProbLog, which has no copy_term/2)."""
    return unified((rename(args[0], {}), args[1]))


# --- integers -----------------------------------------------------------------------


@builtin("between", 3)
def between(args: Args, goal: Term) -> Iterator[Bindings]:
    """Integers only, as in ProbLog (no ``inf``); a lazy generator over the range."""
    low, high, value = args
    if check_mode(args, ["iii", "iiv"], goal) == 0:
        yield from _succeed_if(low.value <= value.value <= high.value)
        return
    for n in range(low.value, high.value + 1):
        yield {value: Number(n)}


def _sum(a: Term_, b: Term_, c: Term_) -> Iterator[Bindings]:
    """Solutions of ``a + b = c`` for integers of which at most one is unbound."""
    if type(c) is Var:
        return unified((c, Number(a.value + b.value)))
    if type(b) is Var:
        return unified((b, Number(c.value - a.value)))
    if type(a) is Var:
        return unified((a, Number(c.value - b.value)))
    return _succeed_if(a.value + b.value == c.value)


@builtin("succ", 2)
def succ(args: Args, goal: Term) -> Iterator[Bindings]:
    """ProbLog's succ/2: no sign checks, so ``succ(X, 0)`` gives ``X = -1``."""
    check_mode(args, ["vi", "iv", "ii"], goal)
    return _sum(args[0], Number(1), args[1])


@builtin("plus", 3)
def plus(args: Args, goal: Term) -> Iterator[Bindings]:
    """``plus(A, B, C)``: A + B = C over integers, any one of them unbound."""
    check_mode(args, ["iii", "iiv", "ivi", "vii"], goal)
    return _sum(*args)


# --- lists --------------------------------------------------------------------------


@builtin("length", 2)
def length(args: Args, goal: Term) -> Iterator[Bindings]:
    """ProbLog's modes: a proper list, or a partial list and a length (negative fails).

    ``length(L, N)`` with both open is an error, as in ProbLog, never an endless enumeration.
    """
    lst, n = args
    items, _ = list_items(lst)
    if check_mode(args, ["Li", "Lv", "li", "vi"], goal) < 2:
        return unified((n, Number(len(items))))
    missing = n.value - len(items)
    if missing < 0:
        return iter(())
    return unified((lst, make_list([*items, *(Var() for _ in range(missing))])))


def _sorted(args: Args, goal: Term, mode: str = "L*", **how) -> Iterator[Bindings]:
    """Unify the last argument with the list argument (``L`` in ``mode``) sorted ``how``."""
    check_mode(args, [mode], goal)
    items = list_items(args[mode.index("L")])[0]
    return unified((args[-1], make_list(sort_terms(items, **how))))


@builtin("sort", 2)
def sort(args: Args, goal: Term) -> Iterator[Bindings]:
    """Standard order without duplicates (variables stay distinct)."""
    return _sorted(args, goal, unique=True)


@builtin("msort", 2)
def msort(args: Args, goal: Term) -> Iterator[Bindings]:
    """Standard order, keeping duplicates (not in ProbLog; SWI's msort/2)."""
    return _sorted(args, goal)


def _argument_key(position: int, goal: Term, signature: str = "") -> Callable[[Term_], Term_]:
    """The subterm an item sorts on: argument ``position`` (of a ``signature`` term)."""

    def key(item: Term_) -> Term_:
        if type(item) is Term and len(item.args) >= position and (
            not signature or item.signature == signature
        ):
            return item.args[position - 1]
        raise _argument_error(goal, f"cannot sort {format_term(item)} on argument {position}",
                              CallModeError if type(item) is Var else InvalidArgumentType)

    return key


@builtin("keysort", 2)
def keysort(args: Args, goal: Term) -> Iterator[Bindings]:
    """Stable sort of Key-Value pairs on Key (not in ProbLog; ISO keysort/2)."""
    return _sorted(args, goal, key=_argument_key(1, goal, "-/2"))


@builtin("sort", 4)
def sort4(args: Args, goal: Term) -> Iterator[Bindings]:
    """``sort(Key, Order, List, Sorted)`` as in SWI (not in ProbLog); stable."""
    key, order = args[0], args[1]
    check_mode(args, ["iaL*"], goal)
    if key.value < 0 or order.functor not in ("@<", "@>", "@=<", "@>="):
        raise _argument_error(goal, "expected Key >= 0 and Order one of @< @> @=< @>=",
                              InvalidArgumentType)
    return _sorted(args, goal, "iaL*", unique=order.functor in ("@<", "@>"),
                   descending=order.functor in ("@>", "@>="),
                   key=_argument_key(key.value, goal) if key.value else None)


# --- atoms and numbers ------------------------------------------------------------------


def _parse_number(text: str) -> int | float | None:
    """ProbLog reads the atom with Python's ``float`` and makes integral values integers."""
    for parse in (int, float):
        try:
            value = parse(text)
        except ValueError:
            continue
        return int(value) if type(value) is float and value.is_integer() else value
    return None


@builtin("atom_number", 2)
def atom_number(args: Args, goal: Term) -> Iterator[Bindings]:
    """ProbLog's atom_number/2: a non-numeric atom fails; ``'3.0'`` reads as ``3``."""
    atom, number = args
    mode = check_mode(args, ["vN", "av", "aN"], goal)
    if mode == 0:
        return unified((atom, Term(str(number))))
    if mode == 2:
        return _succeed_if(atom.functor == str(number))
    value = _parse_number(atom.functor)
    return iter(()) if value is None else unified((number, Number(value)))
