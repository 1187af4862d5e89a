"""Builtins on atoms and numbers as text."""

from __future__ import annotations

from collections.abc import Iterator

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
)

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
        return succeed_if(atom.functor == str(number))
    value = _parse_number(atom.functor)
    return iter(()) if value is None else unified((number, Number(value)))
