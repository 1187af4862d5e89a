"""Builtins on integers (``between/3``, ``succ/2``, ``plus/3``) and the arithmetic ones."""

from __future__ import annotations

from collections.abc import Iterator

from doorlog.grounding import arithmetic
from doorlog.grounding.builtins import (
    Args,
    builtin,
    check_mode,
    succeed_if,
    unified,
)
from doorlog.grounding.unify import Bindings
from doorlog.terms import (
    Number,
    Term,
    Term_,
    Var,
)

# --- integers -----------------------------------------------------------------------


@builtin("between", 3)
def between(args: Args, goal: Term) -> Iterator[Bindings]:
    """Integers only, as in ProbLog (no ``inf``); a lazy generator over the range."""
    low, high, value = args
    if check_mode(args, ["iii", "iiv"], goal) == 0:
        yield from succeed_if(low.value <= value.value <= high.value)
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
    return succeed_if(a.value + b.value == c.value)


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



for (_name, _arity), _function in arithmetic.ARITHMETIC_BUILTINS.items():
    builtin(_name, _arity)(_function)  # is/2 and =:= =\\= < > =< >=
