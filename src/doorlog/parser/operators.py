"""The operator table: Prolog's standard operators plus ProbLog's own.

Priorities follow ProbLog 2's parser (``problog/parser.py``) where ProbLog
defines the operator, and ISO/SWI-Prolog otherwise.  Notably ``::`` (the
probability annotation) and ``~`` (distributional annotation) are 1000 xfx,
so ``0.3::a :- b`` reads as ``(0.3::a) :- b`` and ``0.2::a; 0.5::b`` as
``(0.2::a); (0.5::b)``.

Priorities are stored pre-digested as the maximum priority each argument may
have, which is what the reader needs: ``xfx`` gives (P-1, P-1), ``xfy``
(P-1, P), ``yfx`` (P, P-1); prefix ``fy`` allows P, ``fx`` P-1.
"""

from __future__ import annotations

from typing import NamedTuple


class Infix(NamedTuple):
    priority: int
    left_max: int
    right_max: int


class Prefix(NamedTuple):
    priority: int
    arg_max: int


_INFIX_SPEC: list[tuple[int, str, str]] = [
    (1200, "xfx", ":- --> <-"),
    (1100, "xfy", "; |"),
    (1050, "xfy", "-> *->"),
    (1000, "xfy", ","),
    (1000, "xfx", ":: ~"),
    (990, "xfx", ":="),
    (700, "xfx", "= \\= == \\== @< @> @=< @>= =.. is =:= =\\= < > =< >= =@= \\=@= as"),
    (600, "xfy", ":"),
    (500, "yfx", "+ - /\\ \\/ xor # ><"),
    (400, "yfx", "* / // mod rem << >> div rdiv"),
    (200, "xfx", "**"),
    (200, "xfy", "^"),
]

_PREFIX_SPEC: list[tuple[int, str, str]] = [
    (1200, "fx", ":- ?-"),
    (900, "fy", "\\+ not"),
    (900, "fx", "~"),
    (200, "fy", "- + \\"),
]


def _infix_table() -> dict[str, Infix]:
    table = {}
    for priority, kind, names in _INFIX_SPEC:
        left = priority if kind == "yfx" else priority - 1
        right = priority if kind == "xfy" else priority - 1
        for name in names.split():
            table[name] = Infix(priority, left, right)
    return table


def _prefix_table() -> dict[str, Prefix]:
    table = {}
    for priority, kind, names in _PREFIX_SPEC:
        for name in names.split():
            table[name] = Prefix(priority, priority if kind == "fy" else priority - 1)
    return table


INFIX: dict[str, Infix] = _infix_table()
"""Infix operators by name."""

PREFIX: dict[str, Prefix] = _prefix_table()
"""Prefix operators by name."""


def is_symbol_operator(name: str) -> bool:
    """True for operators spelled with symbol characters (the lexer splits on these)."""
    return (name in INFIX or name in PREFIX) and not name[0].isalpha()
