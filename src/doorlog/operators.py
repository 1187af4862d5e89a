"""The operator table: Prolog's standard operators plus ProbLog's own.

One table for reading and for printing (``doorlog.parser`` and
``doorlog.terms``), so that what is printed reads back as the same term.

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

from collections.abc import Mapping
from types import MappingProxyType
from typing import NamedTuple


class Infix(NamedTuple):
    priority: int
    left_max: int
    right_max: int


class Prefix(NamedTuple):
    priority: int
    arg_max: int


_INFIX_SPEC: tuple[tuple[int, str, str], ...] = (
    (1200, "xfx", ":- --> <-"),
    (1100, "xfy", "; |"),
    (1050, "xfy", "-> *->"),
    (1000, "xfy", ","),
    (1000, "xfx", ":: ~"),
    (990, "xfx", ":="),
    (700, "xfx", "= \\= == \\== @< @> @=< @>= =.. is =:= =\\= < > =< >= =@= \\=@= as"),
    (700, "yfx", "=>"),  # ProbLog's library(collect): Goal => Group/Collector
    (600, "xfy", ":"),
    (500, "yfx", "+ - /\\ \\/ xor # ><"),
    (400, "yfx", "* / // mod rem << >> div rdiv"),
    (200, "xfx", "**"),
    (200, "xfy", "^"),
)

_PREFIX_SPEC: tuple[tuple[int, str, str], ...] = (
    (1200, "fx", ":- ?-"),
    (900, "fy", "\\+ not"),
    (900, "fx", "~"),
    (200, "fy", "- + \\"),
)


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


INFIX: Mapping[str, Infix] = MappingProxyType(_infix_table())
"""Infix operators by name."""

PREFIX: Mapping[str, Prefix] = MappingProxyType(_prefix_table())
"""Prefix operators by name."""

def is_symbol_operator(name: str) -> bool:
    """True for operators spelled with symbol characters (the lexer splits on these)."""
    return (name in INFIX or name in PREFIX) and not name[0].isalpha()


KNOWN_SYMBOLS = frozenset(n for n in (*INFIX, *PREFIX) if is_symbol_operator(n))
_GLUED_PREFIXES = frozenset(n for n in PREFIX if is_symbol_operator(n))


def split_symbols(run: str) -> list[str]:
    """How a run of symbol characters reads: ``=-`` is ``=`` then ``-``.

    A run that is not itself an operator but is an operator followed by
    prefix operators is split, as ProbLog's tokenizer (which knows fixed
    operators only) reads ``X=-1`` and ``a:-\\+b``; other runs (``<=>``,
    ``+++``) stay whole atoms, as in ISO Prolog.
    """
    if not run:
        return []
    if run in KNOWN_SYMBOLS:
        return [run]
    if run[0] == "?" and run[1:] in KNOWN_SYMBOLS:  # ``?::d``, a decision
        return ["?", run[1:]]
    for cut in range(len(run) - 1, 0, -1):
        head = run[:cut]
        if head in KNOWN_SYMBOLS:
            rest = _split_prefixes(run[cut:])
            if rest is not None:
                return [head, *rest]
    return [run]


def _split_prefixes(run: str) -> list[str] | None:
    """``run`` as a sequence of prefix operators (longest first), or None."""
    pieces = []
    while run:
        for size in (2, 1):
            if run[:size] in _GLUED_PREFIXES:
                pieces.append(run[:size])
                run = run[size:]
                break
        else:
            return None
    return pieces
