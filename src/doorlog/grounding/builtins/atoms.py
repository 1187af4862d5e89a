"""Builtins on atoms, numbers and strings as text: ISO's and SWI-Prolog's meanings.

ProbLog 2.3 has ``atom_number/2`` and none of the rest ("Predicates on
Atoms: not supported" in its manual), so the others follow ISO Prolog and
SWI-Prolog: any *text* (an atom, a number or a string) is read where an atom
is expected, so ``atom_length(42, N)`` gives 2, and results are atoms.  The
operations are written once over a ``make`` function that turns the text of
a result into a term, so ``library(string)`` builds its string-valued twins
(``string_concat/3`` ...) from the same code.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from doorlog.errors import InvalidArgumentType, ParseError
from doorlog.grounding.builtins import (
    Args,
    argument_error,
    builtin,
    check_arguments,
    check_mode,
    is_atom,
    is_int,
    succeed_if,
    unified,
)
from doorlog.grounding.unify import Bindings
from doorlog.terms import (
    NIL,
    Number,
    String,
    Term,
    Term_,
    Var,
    format_brief,
    format_term,
    list_items,
    make_list,
    variables,
)

Make = Callable[[str], Term_]
"""How a builtin turns the text of a result into a term: an atom or a string."""


def text_of(term: Term_) -> str:
    """The text of an atom, number or string (callers have checked it is one)."""
    if type(term) is Term:
        return term.functor
    if type(term) is String:
        return term.value
    return str(term)


def atom(text: str) -> Term:
    return Term(text)


def _matches(term: Term_, text: str, make: Make) -> Bindings | None:
    """Bindings making ``term`` the text ``text``: bound text is compared as text
    (``atom_concat(X, 2, '12')`` gives ``X = '1'``), a variable is bound."""
    if type(term) is Var:
        return {term: make(text)}
    return {} if text_of(term) == text else None


# --- atom_number/2 (ProbLog's) ---------------------------------------------------------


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


# --- the operations, for atoms and for strings ---------------------------------------


def text_length(args: Args, goal: Term) -> Iterator[Bindings]:
    """``atom_length(+Text, ?Length)``."""
    check_mode(args, ["tv", "ti"], goal)
    return unified((args[1], Number(len(text_of(args[0])))))


def text_concat(args: Args, goal: Term, make: Make) -> Iterator[Bindings]:
    """``atom_concat(?A, ?B, ?AB)``: joins A and B, or splits a known AB every way."""
    check_arguments(args, ["vt", "vt", "vt"], goal)
    first, second, whole = args
    if type(first) is not Var and type(second) is not Var:
        yield from unified((whole, make(text_of(first) + text_of(second))))
        return
    check_mode(args, ["tt*", "**t"], goal)
    text = text_of(whole)
    if type(first) is not Var:
        splits = [len(text_of(first))] if text.startswith(text_of(first)) else []
    elif type(second) is not Var:
        tail = text_of(second)
        splits = [len(text) - len(tail)] if text.endswith(tail) else []
    else:
        splits = range(len(text) + 1)
    for split in splits:
        bindings = _matches(first, text[:split], make)
        rest = _matches(second, text[split:], make) if bindings is not None else None
        if rest is not None:
            yield {**bindings, **rest}


def sub_text(args: Args, goal: Term, make: Make) -> Iterator[Bindings]:
    """``sub_atom(+Text, ?Before, ?Length, ?After, ?Sub)``: Sub is the part of
    Text that starts after Before characters, Length long, with After left over;
    every such part in turn, by Before and then Length (ISO's order)."""
    check_arguments(args, ["t", "vi", "vi", "vi", "vt"], goal)
    before, length, after, sub = args[1:]
    text = text_of(args[0])
    size = len(text)
    for start, count in _sub_spans(text, before, length, after, sub):
        yield from unified((before, Number(start)), (length, Number(count)),
                           (after, Number(size - start - count)),
                           (sub, make(text[start:start + count])))


def _sub_spans(text: str, before: Term_, length: Term_, after: Term_,
               sub: Term_) -> Iterator[tuple[int, int]]:
    """The (start, length) pairs the known arguments leave open."""
    size = len(text)
    if type(sub) is not Var:
        part = text_of(sub)
        start = text.find(part)
        while start >= 0:
            yield start, len(part)
            start = text.find(part, start + 1)
        return
    if type(before) is not Var:
        starts = [before.value]
    elif type(length) is not Var and type(after) is not Var:
        starts = [size - length.value - after.value]
    else:
        starts = range(size + 1)
    for start in starts:
        if type(length) is not Var:
            counts = [length.value]
        elif type(after) is not Var:
            counts = [size - start - after.value]
        else:
            counts = range(size - start + 1)
        for count in counts:
            if start >= 0 and count >= 0 and start + count <= size:
                yield start, count


def _char(term: Term_, goal: Term) -> str:
    if type(term) is Var:
        raise argument_error(goal, "the list of characters has an unbound element")
    if (is_atom(term) or type(term) is String) and len(text_of(term)) == 1:
        return text_of(term)
    raise argument_error(goal, f"{format_brief(term)} is not a character", InvalidArgumentType)


def _code_char(term: Term_, goal: Term) -> str:
    if type(term) is Var:
        raise argument_error(goal, "the list of codes has an unbound element")
    if is_int(term) and 0 <= term.value <= 0x10FFFF:
        return chr(term.value)
    raise argument_error(goal, f"{format_brief(term)} is not a character code",
                         InvalidArgumentType)


CharacterForm = tuple[Callable[[str], Term_], Callable[[Term_, Term], str]]
"""A character as a list element, and a list element back as a character."""

CHARS: CharacterForm = (lambda c: Term(c), _char)
CODES: CharacterForm = (lambda c: Number(ord(c)), _code_char)
"""How characters are listed: as one-character atoms, or as integer codes; and back."""


def text_list(args: Args, goal: Term, make: Make, form: CharacterForm = CHARS,
              read_code: str = "t",
              ) -> Iterator[Bindings]:
    """``atom_chars(?Text, ?Chars)`` (and codes): Text known gives its
    characters; otherwise Chars must be a proper list, whose text is made into
    Text (or Chars is a string, as SWI-Prolog allows).  ``read_code`` says which
    known Text is accepted (``N``: a number)."""
    thing, items = args
    to_item, from_item = form
    if type(thing) is not Var:
        check_mode(args, [read_code + "*"], goal)
        return unified((items, make_list([to_item(c) for c in text_of(thing)])))
    if type(items) is String:  # "42": SWI-Prolog reads a string as its characters
        return unified((thing, make(items.value)))
    elements, tail = list_items(items)
    if tail != NIL:
        check_mode(args, ["tl", "vL"], goal)
    return unified((thing, make("".join(from_item(e, goal) for e in elements))))


def number_from_text(goal: Term) -> Make:
    """A ``make`` that reads a number in Prolog syntax (``0x1F``, ``-2.5``, ``0'a``)."""

    def make(text: str) -> Number:
        from doorlog.parser import parse_term

        try:
            value = parse_term(text)
        except ParseError:
            value = None
        if type(value) is not Number:
            raise argument_error(goal, f"'{text}' is not a number", InvalidArgumentType)
        return value

    return make


def case_text(args: Args, goal: Term, make: Make, change: Callable[[str], str]
              ) -> Iterator[Bindings]:
    """``upcase_atom(+Text, ?Upper)`` and its kin."""
    check_mode(args, ["t*"], goal)
    return unified((args[1], make(change(text_of(args[0])))))


def read_text(text: Term_, goal: Term) -> Term_:
    """The term written in an atom or string (fresh variables), as ``read/1`` would."""
    from doorlog.parser import parse_term

    try:
        return parse_term(text_of(text))
    except ParseError as error:
        raise ParseError(f"{goal.signature} cannot read {format_brief(text)} as a term: "
                         f"{error.base_message}", goal.location) from None


def term_text(args: Args, goal: Term, make: Make) -> Iterator[Bindings]:
    """``term_to_atom(?Term, ?Text)``: Text known is read, else Term is written
    (quoted where needed, as ``writeq/1``)."""
    term, text = args
    if type(text) is not Var:
        check_mode(args, ["*t"], goal)
        return unified((term, read_text(text, goal)))
    check_mode(args, ["nv"], goal)
    return unified((text, make(format_term(term))))


# --- the atom builtins ---------------------------------------------------------------


builtin("atom_length", 2)(text_length)
builtin("atom_concat", 3)(lambda args, goal: text_concat(args, goal, atom))
builtin("sub_atom", 5)(lambda args, goal: sub_text(args, goal, atom))
builtin("atom_chars", 2)(lambda args, goal: text_list(args, goal, atom))
builtin("atom_codes", 2)(lambda args, goal: text_list(args, goal, atom, CODES))
builtin("number_chars", 2)(
    lambda args, goal: text_list(args, goal, number_from_text(goal), CHARS, "N"))
builtin("number_codes", 2)(
    lambda args, goal: text_list(args, goal, number_from_text(goal), CODES, "N"))
builtin("upcase_atom", 2)(lambda args, goal: case_text(args, goal, atom, str.upper))
builtin("downcase_atom", 2)(lambda args, goal: case_text(args, goal, atom, str.lower))
# Writing a term shows its variables, which its instances do not have.
builtin("term_to_atom", 2, tests_instantiation=True)(
    lambda args, goal: term_text(args, goal, atom))


@builtin("char_code", 2)
def char_code(args: Args, goal: Term) -> Iterator[Bindings]:
    """``char_code(?Char, ?Code)``: a one-character atom and its code."""
    char, code = args
    if check_mode(args, ["a*", "vi"], goal) == 0:
        return unified((code, Number(ord(_char(char, goal)))))
    return unified((char, Term(_code_char(code, goal))))


@builtin("atom_to_term", 3)
def atom_to_term(args: Args, goal: Term) -> Iterator[Bindings]:
    """``atom_to_term(+Text, -Term, -Bindings)``: Bindings lists ``'Name'=Var`` for
    each named variable of the text, in order of first occurrence (SWI-Prolog's)."""
    check_mode(args, ["t**"], goal)
    term = read_text(args[0], goal)
    named = [Term("=", (Term(v.name), v)) for v in variables(term) if v.name != "_"]
    return unified((args[1], term), (args[2], make_list(named)))


__all__ = ["CHARS", "CODES", "atom", "case_text", "number_from_text",
           "read_text", "sub_text", "term_text", "text_concat", "text_length", "text_list",
           "text_of"]
