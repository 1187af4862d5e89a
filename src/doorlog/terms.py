"""Prolog terms: the data that every stage after the parser speaks.

Four kinds of term, all immutable and hashable:

- ``Var``: a logic variable; equal only to itself (renaming makes fresh ones).
- ``Term``: an atom (no arguments) or a compound ``f(a1, ..., an)``.
- ``Number``: an int or float; ``1`` and ``1.0`` are different terms, as in Prolog.
- ``String``: a double-quoted string.

Lists are ``'.'/2`` cells ending in the atom ``[]``, as in ProbLog.  Terms can be
deep (a 10,000-element list is a 10,000-deep term), so equality, hashing and
printing never recurse in Python: hashes are computed once at construction from
the children's cached hashes, and comparison and printing walk explicit stacks.

>>> t = Term("f", (Term("a"), Number(1)))
>>> str(t)
'f(a,1)'
>>> str(make_list([Number(1), Number(2)]))
'[1, 2]'
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable

from doorlog.errors import Location
from doorlog.operators import INFIX, PREFIX, is_symbol_operator, split_symbols


class Var:
    """A logic variable.  Two ``Var`` objects are the same variable only if identical."""

    __slots__ = ("name", "serial")
    _fresh = itertools.count()

    def __init__(self, name: str | None = None):
        self.serial = next(Var._fresh)  # creation order: the standard order of variables
        self.name = name if name is not None else f"_{self.serial}"

    def __repr__(self) -> str:
        return self.name

    __str__ = __repr__


class Number:
    """An integer or a float constant."""

    __slots__ = ("value", "_hash")

    def __init__(self, value: int | float):
        self.value = value
        self._hash = hash((type(value), value))

    def __eq__(self, other: object) -> bool:
        return (
            type(other) is Number
            and type(other.value) is type(self.value)
            and other.value == self.value
        )

    def __hash__(self) -> int:
        return self._hash

    def __repr__(self) -> str:
        return repr(self.value)

    __str__ = __repr__


class String:
    """A double-quoted string constant."""

    __slots__ = ("value", "_hash")

    def __init__(self, value: str):
        self.value = value
        self._hash = hash(("String", value))

    def __eq__(self, other: object) -> bool:
        return type(other) is String and other.value == self.value

    def __hash__(self) -> int:
        return self._hash

    def __repr__(self) -> str:
        return '"' + self.value.replace("\\", "\\\\").replace('"', '\\"') + '"'

    __str__ = __repr__


class Term:
    """An atom or a compound term.

    ``quoted`` marks an atom written in quotes although it needs none
    (``'plain'``): ProbLog keeps it distinct from ``plain`` for ``==`` and clause
    matching, yet lets ``=`` unify the two.  ``location`` is where the parser
    saw the term; it takes no part in equality.
    """

    __slots__ = ("functor", "args", "quoted", "location", "ground", "_hash")

    def __init__(
        self,
        functor: str,
        args: tuple[Term_, ...] = (),
        quoted: bool = False,
        location: Location | None = None,
    ):
        self.functor = functor
        self.args = args
        self.quoted = quoted
        self.location = location
        ground = True
        for arg in args:
            kind = type(arg)
            if kind is Var or (kind is Term and not arg.ground):
                ground = False
                break
        self.ground = ground
        self._hash = hash((functor, quoted, args))  # the arguments' hashes are cached

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def signature(self) -> str:
        """``name/arity``, as ProbLog names predicates in messages."""
        return f"{self.functor}/{len(self.args)}"

    @property
    def key(self) -> tuple[str, int]:
        """The predicate this term calls: (functor, arity); quoted atoms are distinct."""
        return (("'" + self.functor) if self.quoted else self.functor, len(self.args))

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Term or other._hash != self._hash:
            return False
        return _structurally_equal(self, other)

    def __repr__(self) -> str:
        return format_term(self)

    __str__ = __repr__


Term_ = Var | Term | Number | String
"""Any term."""

NIL = Term("[]")
TRUE = Term("true")


def _structurally_equal(a: Term, b: Term) -> bool:
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if x is y:
            continue
        if type(x) is not Term or type(y) is not Term:
            if x != y:
                return False
            continue
        if (
            x._hash != y._hash
            or x.functor != y.functor
            or x.quoted != y.quoted
            or len(x.args) != len(y.args)
        ):
            return False
        stack.extend(zip(x.args, y.args, strict=True))
    return True


def atom(name: str) -> Term:
    return Term(name)


def make_list(items: Iterable[Term_], tail: Term_ = NIL) -> Term_:
    """Build a Prolog list from Python items (iteratively, so long lists are fine)."""
    result = tail
    for item in reversed(list(items)):
        result = Term(".", (item, result))
    return result


def list_items(term: Term_) -> tuple[list[Term_], Term_]:
    """Split a list into its elements and its tail (``[]`` for a proper list)."""
    items = []
    while type(term) is Term and term.functor == "." and len(term.args) == 2:
        items.append(term.args[0])
        term = term.args[1]
    return items, term


def is_ground(term: Term_) -> bool:
    kind = type(term)
    return kind is not Var and (kind is not Term or term.ground)


def variables(term: Term_) -> list[Var]:
    """The variables of a term, in left-to-right order of first occurrence."""
    seen: dict[Var, None] = {}
    stack = [term]
    while stack:
        t = stack.pop()
        if type(t) is Var:
            seen.setdefault(t)
        elif type(t) is Term and t.args:
            stack.extend(reversed(t.args))
    return list(seen)


# --- printing ----------------------------------------------------------------

_PLAIN_ATOM = re.compile(r"[^\W\d_A-Z]\w*\Z")
_SYMBOL_ATOM = re.compile(r"[+\-*/\\^<>=~:.?@#&$]+\Z")
_SYMBOL_CHARS = frozenset("+-*/\\^<>=~:.?@#&$")
_SOLO_ATOMS = {"[]", "!", ";", "{}"}
_SPACED = {",": ", ", ";": "; ", "|": "|"}
"""Infix operators printed with a fixed layout; the others by their spelling:
letters get spaces (``a xor b``), symbols are glued (``a=b``) where that reads back."""


def is_plain_name(name: str) -> bool:
    """True if ``name`` is an atom without quotes: a letter that does not start a
    variable (lower case, or a letter without case), then letters, digits, ``_``."""
    return _PLAIN_ATOM.match(name) is not None and not name[0].isupper()


def reads_unquoted(name: str) -> bool:
    """True if ``name`` written without quotes reads back as that one atom.

    Such an atom written in quotes (``'plain'``, ``'<'``, ``'[]'``) is, as in
    ProbLog, a different atom for ``==`` and clause matching (``Term.quoted``).
    """
    if is_plain_name(name) or name in _SOLO_ATOMS:
        return True
    return (_SYMBOL_ATOM.match(name) is not None and split_symbols(name) == [name]
            and ("." not in name or name == "=..") and "/*" not in name)


def format_atom(name: str, quoted: bool = False) -> str:
    """An atom as ProbLog writes it: quoted where needed, or where it was written so."""
    if not quoted and reads_unquoted(name):
        return name
    escaped = name.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n")
    if not escaped.isprintable():  # other control characters as ISO's \xHEX\
        escaped = "".join(c if c.isprintable() else f"\\x{ord(c):x}\\" for c in escaped)
    return f"'{escaped}'"


Piece = tuple[Term_, int] | str


class _Glue(str):
    """An operator's spelling, spaced from a neighbour it would otherwise fuse with."""


class _PrefixGlue(_Glue):
    """A prefix operator's spelling, also spaced from a ``(`` (``-(a)`` is functional)."""


def format_term(term: Term_) -> str:
    """A term as ProbLog prints it: ``f(a,b)``, ``[a, b]``, ``X-Y``, ``a xor b``.

    What it prints reads back as the same term (operators bracketed by
    priority, ``- 1`` for minus applied to 1, quotes where the atom needs them).
    """
    out: list[str] = []
    # Work items: a term to print under the maximum priority its context
    # allows, or text.
    stack: list[Piece] = [(term, 1200)]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        t, max_priority = item
        if type(t) is not Term:
            out.append(str(t))
        elif not t.args:
            out.append(format_atom(t.functor, t.quoted))
        else:
            stack.extend(reversed(_format_compound(t, max_priority)))
    return _join(out)


def format_brief(term: Term_, limit: int = 60) -> str:
    """A term as printed, cut to ``limit`` characters with ``...`` (for messages)."""
    text = format_term(term)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _join(out: list[str]) -> str:
    """Concatenate, spacing a symbolic operator from symbol characters beside it."""
    parts = []
    for i, piece in enumerate(out):
        if isinstance(piece, _Glue):
            before = parts[-1][-1:] if parts else ""
            after = next((out[j][:1] for j in range(i + 1, len(out)) if out[j]), "")
            spaced_after = after in _SYMBOL_CHARS or (
                after == "(" and type(piece) is _PrefixGlue)
            piece = (" " if before and before in _SYMBOL_CHARS else "") + piece + (
                " " if after and spaced_after else "")
        parts.append(piece)
    return "".join(parts)


def _format_compound(t: Term, max_priority: int) -> list[Piece]:
    name, args = t.functor, t.args
    if name == "." and len(args) == 2:
        return _format_list(t)
    if name == "{}" and len(args) == 1 and not t.quoted:
        return ["{", (args[0], 1200), "}"]
    if len(args) == 2 and name in INFIX and not t.quoted:
        priority, left, right = INFIX[name]
        parts = [_operand(args[0], left), _infix_spelling(name, args[1]),
                 _operand(args[1], right)]
        return ["(", *parts, ")"] if priority > max_priority else parts
    if (len(args) == 1 and name in PREFIX and not t.quoted and not _is_operator_atom(args[0])
            and not (type(args[0]) is Number and name in ("-", "+"))):  # - 1 is a number
        priority, arg_max = PREFIX[name]
        parts = [_prefix_spelling(name, args[0]), _operand(args[0], arg_max)]
        return ["(", *parts, ")"] if priority > max_priority else parts
    parts: list[Piece] = [format_atom(name, t.quoted) + "("]
    for i, arg in enumerate(args):
        if i:
            parts.append(",")
        parts.append((arg, 999))
    parts.append(")")
    return parts


def _infix_spelling(name: str, right: Term_) -> str:
    if name in _SPACED:
        return _SPACED[name]
    if not is_symbol_operator(name) or name in (":-", "-->", "<-", "->", "*->", ":="):
        return f" {name} "
    return _Glue(name)


def _prefix_spelling(name: str, arg: Term_) -> str:
    """``-a``, ``\\+a``, but ``\\+ 1``, ``- []`` and ``not a``."""
    if name[0].isalpha():
        return name + " "
    if type(arg) is Number or (type(arg) is Term and not arg.args and not arg.quoted
                               and arg.functor in ("[]", "{}")):
        return name + " "
    return _PrefixGlue(name)


def _is_operator_atom(term: Term_) -> bool:
    return type(term) is Term and not term.args and not term.quoted and (
        term.functor in INFIX or term.functor in PREFIX or term.functor in (",", "|"))


def _operand(term: Term_, max_priority: int) -> Piece:
    """An operator's argument; an operator atom there is bracketed: ``(-)=a``."""
    if _is_operator_atom(term):
        return "(" + format_atom(term.functor) + ")"
    return (term, max_priority)


def _format_list(t: Term) -> list[Piece]:
    items, tail = list_items(t)
    parts: list[Piece] = ["["]
    for i, item in enumerate(items):
        if i:
            parts.append(", ")
        parts.append((item, 999))
    if tail != NIL:
        parts.extend(["|", (tail, 999)])
    parts.append("]")
    return parts
