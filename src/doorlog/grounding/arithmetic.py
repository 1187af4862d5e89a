"""Arithmetic evaluation for ``is/2`` and the numeric comparisons, with ProbLog's semantics.

ProbLog evaluates expressions with Python's own operators (``problog/logic.py``,
``_arithmetic_functions``), and where that differs from ISO Prolog doorlog
follows ProbLog, so that programs give the same answers:

- ``/`` is true division and always gives a float (``9 / 3`` is ``3.0``);
- ``//`` and ``div`` round toward negative infinity (``-7 // 2`` is ``-4``);
- ``mod`` *and* ``rem`` take the sign of the divisor (ProbLog defines both as
  Python's ``%``: ``-7 rem 3`` is ``2``, not ISO's ``-1``);
- ``**`` and ``^`` are Python's ``**``: integer for integer operands and a
  non-negative exponent, float otherwise (``2 ^ -1`` is ``0.5``);
- ``integer/1``, ``float_integer_part/1`` truncate toward zero and give an
  integer; ``round/1`` rounds half to even (Python's ``round``);
- ``sign/1`` always gives an integer; ``min``/``max`` return the operand itself;
- ``exp/2`` is ``pow`` and ``atan/2`` is ``atan2``.

Beyond ProbLog, doorlog adds ``log/2`` (``log(B, X)``, logarithm of X to base
B), ``msb/1`` and a working ``truncate/1``, and turns every Python failure
(``sqrt(-1)``, ``1.5 >> 1``, overflow) into an ``ArithmeticError``
instead of crashing.  Evaluation walks an explicit stack, so long sums such as
``1+1+...+1`` are fine.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterator
from types import MappingProxyType

from doorlog.errors import ArithmeticError, CallModeError, Location
from doorlog.grounding.unify import Bindings, unify
from doorlog.terms import Number, Term, Term_, Var, format_term, is_ground

Value = int | float

FLOAT_PRECISION: int | None = 15
"""Digits ProbLog keeps of a float it stores as a constant (``Constant.FLOAT_PRECISION``).

ProbLog rounds every float result of ``is/2`` to this many decimals, so
``X is 0.1 + 0.2`` gives ``0.3``; doorlog does the same (see ``number_term``).
Set to None for unrounded results.
"""

MAX_INTEGER_BITS = 1 << 22
"""Largest integer result of ``**`` or ``<<``; beyond it Python would stall or exhaust memory."""


# --- the evaluable functors --------------------------------------------------------


def _divide(a: Value, b: Value) -> float:
    return a / b


def _floor_divide(a: Value, b: Value) -> Value:
    return a // b


def _modulo(a: Value, b: Value) -> Value:
    return a % b


def _power(a: Value, b: Value) -> Value:
    if type(a) is int and type(b) is int and abs(a) > 1 and b * a.bit_length() > MAX_INTEGER_BITS:
        raise OverflowError("integer result too large")
    result = a**b
    if isinstance(result, complex):
        raise ValueError("complex result")
    return result


def _shift_left(a: int, b: int) -> int:
    if b > MAX_INTEGER_BITS:
        raise OverflowError("integer result too large")
    return a << b


def _log_base(base: Value, x: Value) -> float:
    return math.log(x) / math.log(base)


def _msb(x: int) -> int:
    if x <= 0:
        raise ValueError("msb/1 needs a positive integer")
    return x.bit_length() - 1


def _sign(x: Value) -> int:
    return 1 if x > 0 else -1 if x < 0 else 0


def _fractional_part(x: Value) -> Value:
    return x - int(x)


_FUNCTIONS: dict[tuple[str, int], Callable[..., Value]] = {
    ("+", 2): lambda a, b: a + b,
    ("-", 2): lambda a, b: a - b,
    ("*", 2): lambda a, b: a * b,
    ("/", 2): _divide,
    ("//", 2): _floor_divide,
    ("div", 2): _floor_divide,
    ("mod", 2): _modulo,
    ("rem", 2): _modulo,
    ("**", 2): _power,
    ("^", 2): _power,
    ("exp", 2): math.pow,
    ("min", 2): min,
    ("max", 2): max,
    ("atan", 2): math.atan2,
    ("atan2", 2): math.atan2,
    ("log", 2): _log_base,
    ("+", 1): lambda a: a,
    ("-", 1): lambda a: -a,
    ("abs", 1): abs,
    ("sign", 1): _sign,
    ("integer", 1): int,
    ("float", 1): float,
    ("float_integer_part", 1): int,
    ("float_fractional_part", 1): _fractional_part,
    ("truncate", 1): math.trunc,
    ("round", 1): round,
    ("ceiling", 1): math.ceil,
    ("floor", 1): math.floor,
    ("pi", 0): lambda: math.pi,
    ("e", 0): lambda: math.e,
    ("inf", 0): lambda: math.inf,
    ("nan", 0): lambda: math.nan,
    ("epsilon", 0): lambda: sys.float_info.epsilon,
}
for _name in ("exp", "log", "log10", "sqrt", "sin", "cos", "tan", "asin", "acos", "atan",
              "sinh", "cosh", "tanh", "asinh", "acosh", "atanh", "lgamma", "gamma",
              "erf", "erfc"):
    _FUNCTIONS[(_name, 1)] = getattr(math, _name)

# Bitwise functions: Python accepts only integers, which is also Prolog's rule.
_INTEGER_FUNCTIONS: dict[tuple[str, int], Callable[..., int]] = {
    (">>", 2): lambda a, b: a >> b,
    ("<<", 2): _shift_left,
    ("/\\", 2): lambda a, b: a & b,
    ("\\/", 2): lambda a, b: a | b,
    ("xor", 2): lambda a, b: a ^ b,
    ("#", 2): lambda a, b: a ^ b,
    ("><", 2): lambda a, b: a ^ b,
    ("\\", 1): lambda a: ~a,
    ("msb", 1): _msb,
}

# --- evaluation --------------------------------------------------------------------


def evaluate(expr: Term_, location: Location | None = None) -> Value:
    """The value of an arithmetic expression, or an error blaming ``location``.

    An unbound variable raises ``CallModeError`` (as ProbLog's ``is/2`` does for
    a non-ground expression); a non-evaluable atom, compound or string raises
    ``ArithmeticError``, and so does a failed operation (``1 / 0``).
    Arguments are evaluated left to right, after checking the functor.
    """
    if type(expr) is Number:
        return expr.value
    values: list[Value] = []
    # (term, False) evaluates a subterm; (term, True) applies its functor to the
    # values of its arguments, which are then on top of ``values``.
    stack: list[tuple[Term_, bool]] = [(expr, False)]
    while stack:
        term, apply = stack.pop()
        if apply:
            n = len(term.args)
            args = values[-n:]
            del values[-n:]
            values.append(_apply(term, args, location))
        elif type(term) is Number:
            values.append(term.value)
        elif type(term) is Term:
            _function(term, location)
            if term.args:
                stack.append((term, True))
                stack.extend((arg, False) for arg in reversed(term.args))
            else:
                values.append(_apply(term, [], location))
        elif type(term) is Var:
            raise CallModeError(
                f"Arithmetic on an unbound variable: {format_term(expr)}", location
            )
        else:
            raise ArithmeticError(f"Not a number: {format_term(term)}", location)
    return values[0]


def _function(term: Term, location: Location | None) -> Callable[..., Value]:
    """The Python function for a functor; quoting is ignored, as ProbLog unquotes names."""
    key = (term.functor, len(term.args))
    function = _FUNCTIONS.get(key) or _INTEGER_FUNCTIONS.get(key)
    if function is None:
        raise ArithmeticError(
            f"Unknown function '{term.functor}'/{len(term.args)}", location
        )
    return function


def _apply(term: Term, args: list[Value], location: Location | None) -> Value:
    """Apply one functor, translating Python's exceptions into doorlog errors."""
    key = (term.functor, len(args))
    function = _FUNCTIONS.get(key)
    if function is None:
        function = _function(term, location)
        if not all(type(a) is int for a in args):
            raise ArithmeticError(
                f"Integer expected in {term.functor}/{len(args)}: {format_term(term)}",
                location)
    try:
        return function(*args)
    except ZeroDivisionError:
        raise ArithmeticError("Division by zero", location) from None
    except OverflowError as error:
        raise ArithmeticError(
            f"Arithmetic overflow in {term.functor}/{len(args)} ({error})", location
        ) from None
    except (ValueError, TypeError) as error:
        raise ArithmeticError(
            f"Undefined arithmetic result for {term.functor}/{len(args)} ({error})", location
        ) from None


# --- the builtins is/2 and =:= =\\= < > =< >= -------------------------------------------


def number_term(value: Value) -> Number:
    """The constant ``is/2`` binds: floats rounded to ``FLOAT_PRECISION`` as ProbLog does."""
    if FLOAT_PRECISION is not None and type(value) is float:
        value = round(value, FLOAT_PRECISION)
    return Number(value)


_COMPARISONS: dict[str, Callable[[Value, Value], bool]] = {
    "=:=": lambda a, b: a == b,
    "=\\=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    ">": lambda a, b: a > b,
    "=<": lambda a, b: a <= b,
    ">=": lambda a, b: a >= b,
}


def _require_ground(args: tuple[Term_, ...], goal: Term, expected: str) -> None:
    """ProbLog's mode check for these builtins: the expression side(s) must be ground."""
    if is_ground(args[1]) and (expected[0] == "a" or is_ground(args[0])):
        return
    if not all(is_ground(a) for a, mode in zip(args, expected.split(", "), strict=True)
               if mode == "ground"):
        raise CallModeError(
            f"Invalid argument types for call to '{goal.signature}': "
            f"arguments: ({', '.join(map(format_term, args))}), expected: ({expected})",
            goal.location,
        )


def _evaluate_in(goal: Term, expr: Term_) -> Value:
    """Evaluate an argument of ``goal``, naming the goal in errors as ProbLog does."""
    try:
        return evaluate(expr, goal.location)
    except ArithmeticError as error:
        raise ArithmeticError(
            f"Error while evaluating {format_term(goal)}: {error.base_message}", goal.location
        ) from None


def is_builtin(args: tuple[Term_, ...], goal: Term) -> Iterator[Bindings]:
    """``X is Expr``: evaluate the ground Expr and unify X with the (rounded) result."""
    _require_ground(args, goal, "any, ground")
    result = number_term(_evaluate_in(goal, args[1]))
    bindings: Bindings = {}
    if unify(args[0], result, bindings):
        yield bindings


def _comparison(operator: str) -> Callable[[tuple[Term_, ...], Term], Iterator[Bindings]]:
    test = _COMPARISONS[operator]

    def compare_numbers(args: tuple[Term_, ...], goal: Term) -> Iterator[Bindings]:
        """Both sides must be ground; they are compared by value (``1 =:= 1.0``)."""
        _require_ground(args, goal, "ground, ground")
        if test(_evaluate_in(goal, args[0]), _evaluate_in(goal, args[1])):
            yield {}

    return compare_numbers


ARITHMETIC_BUILTINS = MappingProxyType({("is", 2): is_builtin} | {
    (operator, 2): _comparison(operator) for operator in _COMPARISONS
})
"""The arithmetic builtins, registered in ``builtins.BUILTINS``."""
