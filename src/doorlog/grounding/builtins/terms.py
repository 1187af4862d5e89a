"""Builtins on terms: unification, comparison, type tests, building and taking apart."""

from __future__ import annotations

from collections.abc import Callable, Iterator

from doorlog.errors import CallModeError, InvalidArgumentType
from doorlog.grounding.builtins import (
    Args,
    Builtin,
    argument_error,
    builtin,
    check_mode,
    is_atom,
    is_int,
    is_list,
    succeed_if,
    unified,
)
from doorlog.grounding.standard_order import compare_terms
from doorlog.grounding.unify import Bindings, rename, unify
from doorlog.terms import (
    Number,
    String,
    Term,
    Term_,
    Var,
    is_ground,
    list_items,
    make_list,
)

# --- unification and comparison -----------------------------------------------------


builtin("=", 2)(lambda args, goal: unified((args[0], args[1])))
builtin("\\=", 2, tests_instantiation=True)(lambda args, goal: succeed_if(
    not unify(args[0], args[1], {}, lenient_quotes=True)))
builtin("==", 2, tests_instantiation=True)(lambda args, goal: succeed_if(args[0] == args[1]))
builtin("\\==", 2, tests_instantiation=True)(
    lambda args, goal: succeed_if(args[0] != args[1]))


def _order_test(test: Callable[[int], bool]) -> Builtin:
    return lambda args, goal: succeed_if(test(compare_terms(args[0], args[1])))


for _name, _test in {"@<": lambda c: c < 0, "@>": lambda c: c > 0,
                     "@=<": lambda c: c <= 0, "@>=": lambda c: c >= 0}.items():
    builtin(_name, 2, tests_instantiation=True)(_order_test(_test))


@builtin("compare", 3, tests_instantiation=True)
def compare(args: Args, goal: Term) -> Iterator[Bindings]:
    """``compare(Order, A, B)``; Order must be unbound or one of ``<`` ``=`` ``>``."""
    order, a, b = args
    check_mode(args, ["<**", "v**"], goal)
    symbol = {-1: "<", 0: "=", 1: ">"}[compare_terms(a, b)]
    if type(order) is Var:
        return unified((order, Term(symbol)))
    return succeed_if(order.functor == symbol)




# --- type tests (ProbLog's definitions) ----------------------------------------------


def _type_test(test: Callable[[Term_], bool]) -> Builtin:
    return lambda args, goal: succeed_if(test(args[0]))


def _is_primitive(t: Term_) -> bool:
    """Nonvar and not compound: ProbLog's ``_is_atomic``, which counts strings."""
    return type(t) is not Var and not (type(t) is Term and t.args)


_TYPE_TESTS: dict[str, Callable[[Term_], bool]] = {
    "var": lambda t: type(t) is Var,
    "nonvar": lambda t: type(t) is not Var,
    "atom": is_atom,
    "number": lambda t: type(t) is Number,
    "integer": is_int,
    "float": lambda t: type(t) is Number and type(t.value) is float,
    # ProbLog's atomic/1 is "atom or number": strings are not atomic there.
    "atomic": lambda t: is_atom(t) or type(t) is Number,
    "compound": lambda t: type(t) is Term and bool(t.args),
    "callable": lambda t: type(t) is Term,
    "is_list": is_list,
    "ground": is_ground,
    "simple": lambda t: type(t) is Var or _is_primitive(t),
    "primitive": _is_primitive,
    "rational": lambda t: False,
}
for _name, _test in _TYPE_TESTS.items():
    builtin(_name, 1, tests_instantiation=True)(_type_test(_test))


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
        raise argument_error(goal, "non-empty list for arg #2 if arg #1 is a variable")
    if len(items) == 1:
        return unified((term, items[0]))
    if not is_atom(items[0]):
        raise argument_error(goal, "atom as first element in list if arg #1 is a variable",
                              CallModeError if type(items[0]) is Var else InvalidArgumentType)
    return unified((term, Term(items[0].functor, tuple(items[1:]), items[0].quoted)))


@builtin("functor", 3)
def functor(args: Args, goal: Term) -> Iterator[Bindings]:
    """``functor(T, Name, Arity)``; building T also accepts a number or string with arity 0."""
    term, name, arity = args
    if type(term) is not Var:
        return unified((name, _name_atom(term)),
                       (arity, Number(len(term.args) if type(term) is Term else 0)))
    if is_int(arity) and arity.value == 0 and type(name) in (Number, String):
        return unified((term, name))
    check_mode(args, ["vai"], goal)
    if arity.value < 0:
        raise argument_error(goal, "arity must not be negative", InvalidArgumentType)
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


@builtin("copy_term", 2, tests_instantiation=True)
def copy_term(args: Args, goal: Term) -> Iterator[Bindings]:
    """A copy with fresh variables (beyond ProbLog, which has no copy_term/2)."""
    return unified((rename(args[0], {}), args[1]))
