"""``library(string)``: ProbLog's string predicates, and SWI-Prolog's on strings.

ProbLog 2.3 exports ``concat/2``, ``join/3``, ``str2lst/2``, ``lst2str/2``,
``str2int/2`` and ``sub_string/5``; they read atoms or strings and give
atoms, as there.  doorlog keeps their meaning where ProbLog gets it wrong:
``str2int('42', N)`` and ``str2lst('', L)`` (which crash or give quote
characters in ProbLog) give ``42`` and ``[]``, a text that is not an integer
makes ``str2int/2`` fail (as ``atom_number/2`` does), and ``sub_string/5``
(whose helper ProbLog 2.3 does not define) has SWI-Prolog's meaning.

From SWI-Prolog come the predicates on strings proper (``"text"``), each
giving strings: ``string/1``, ``string_concat/3``, ``string_length/2``,
``string_chars/2``, ``string_codes/2``, ``string_to_atom/2``,
``atom_string/2``, ``number_string/2``, ``term_string/2``,
``string_lower/2``, ``string_upper/2``, ``split_string/4`` and
``sub_string/5``.  They share their code with the atom builtins
(``doorlog.grounding.builtins.atoms``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from types import MappingProxyType

from doorlog.grounding.builtins import (
    Args,
    Builtin,
    check_mode,
    succeed_if,
    testing_instantiation,
    unified,
)
from doorlog.grounding.builtins.atoms import (
    CHARS,
    CODES,
    atom,
    case_text,
    number_from_text,
    sub_text,
    term_text,
    text_concat,
    text_length,
    text_list,
    text_of,
)
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.unify import Bindings
from doorlog.terms import Number, String, Term, Term_, Var, format_term, list_items, make_list


def install(db: ClauseDB, folder: Path | None) -> None:
    db.externs.update(PREDICATES)


def _piece(term: Term_) -> str:
    """An element's text for concat/2 and join/3: atoms, numbers and strings as
    their text, any other term as written (ProbLog's)."""
    if type(term) is Var or (type(term) is Term and term.args):
        return format_term(term)
    return text_of(term)


def _join(separator: str, items: Term_) -> str:
    return separator.join(_piece(item) for item in list_items(items)[0])


def concat(args: Args, goal: Term) -> Iterator[Bindings]:
    """``concat(+List, ?Atom)``: the elements' texts run together."""
    check_mode(args, ["Lv", "Ls"], goal)
    return unified((args[1], atom(_join("", args[0]))))


def join(args: Args, goal: Term) -> Iterator[Bindings]:
    """``join(+Separator, +List, ?Atom)``: the elements' texts, separated."""
    check_mode(args, ["sLv", "sLs"], goal)
    return unified((args[2], atom(_join(text_of(args[0]), args[1]))))


def str2lst(args: Args, goal: Term) -> Iterator[Bindings]:
    """``str2lst(+Text, ?Characters)``: one-character atoms."""
    check_mode(args, ["sv", "sL"], goal)
    return unified((args[1], make_list([Term(c) for c in text_of(args[0])])))


def str2int(args: Args, goal: Term) -> Iterator[Bindings]:
    """``str2int(+Text, ?Integer)``: fails for a text that is not an integer."""
    check_mode(args, ["sv", "si"], goal)
    try:
        value = int(text_of(args[0]))
    except ValueError:
        return succeed_if(False)
    return unified((args[1], Number(value)))


def split_string(args: Args, goal: Term) -> Iterator[Bindings]:
    """SWI-Prolog's ``split_string(+Text, +SepChars, +PadChars, ?Parts)``: Text cut
    at every character of SepChars, then each part stripped of PadChars at both
    ends (with no SepChars, Text is only stripped)."""
    check_mode(args, ["ttt*"], goal)
    text, separators, padding = (text_of(a) for a in args[:3])
    parts = [""]
    for char in text:
        if char in separators:
            parts.append("")
        else:
            parts[-1] += char
    return unified((args[3], make_list([String(p.strip(padding)) for p in parts])))


def _converse(args: Args, goal: Term, make_first, make_second) -> Iterator[Bindings]:
    """A two-way conversion between texts: the second made from a known first,
    else the first from a known second (``atom_string/2``, ``string_to_atom/2``)."""
    first, second = args
    if type(first) is not Var:
        check_mode(args, ["t*"], goal)
        return unified((second, make_second(text_of(first))))
    check_mode(args, ["vt"], goal)
    return unified((first, make_first(text_of(second))))


def number_string(args: Args, goal: Term) -> Iterator[Bindings]:
    """``number_string(?Number, ?String)``: the string is read if known (blanks
    around the number allowed), else the number written."""
    number, text = args
    if type(text) is not Var:
        check_mode(args, ["*t"], goal)
        return unified((number, number_from_text(goal)(text_of(text).strip())))
    check_mode(args, ["Nv"], goal)
    return unified((text, String(str(number))))


PREDICATES: Mapping[tuple[str, int], Builtin] = MappingProxyType({
    ("concat", 2): concat,
    ("join", 3): join,
    ("str2lst", 2): str2lst,
    ("lst2str", 2): lambda args, goal: concat(args, goal),
    ("str2int", 2): str2int,
    ("sub_string", 5): lambda args, goal: sub_text(args, goal, String),
    ("string", 1): testing_instantiation(lambda args, goal: succeed_if(type(args[0]) is String)),
    ("string_concat", 3): lambda args, goal: text_concat(args, goal, String),
    ("string_length", 2): text_length,
    ("string_chars", 2): lambda args, goal: text_list(args, goal, String, CHARS),
    ("string_codes", 2): lambda args, goal: text_list(args, goal, String, CODES),
    ("string_to_atom", 2): lambda args, goal: _converse(args, goal, String, atom),
    ("atom_string", 2): lambda args, goal: _converse(args, goal, atom, String),
    ("number_string", 2): number_string,
    ("term_string", 2): testing_instantiation(lambda args, goal: term_text(args, goal, String)),
    ("string_lower", 2): lambda args, goal: case_text(args, goal, String, str.lower),
    ("string_upper", 2): lambda args, goal: case_text(args, goal, String, str.upper),
    ("split_string", 4): split_string,
})
"""The library's predicates, installed as externs; ``string/1`` and
``term_string/2`` answer otherwise for a variable than for its instances."""
