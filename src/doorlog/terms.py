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
        self.ground = all(type(a) is not Var and (type(a) is not Term or a.ground) for a in args)
        self._hash = hash((functor, quoted, len(args), *(hash(a) for a in args)))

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

_PLAIN_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
_SYMBOL_ATOM = re.compile(r"[+\-*/\\^<>=~:.?@#&$]+\Z")
_SOLO_ATOMS = {"[]", "!", ";", "{}"}

# Operators printed infix: name -> (priority, left max, right max).
_INFIX = {
    ":-": (1200, 1199, 1199), "->": (1050, 1049, 1050), ";": (1100, 1099, 1100),
    ",": (1000, 999, 1000), "::": (1000, 999, 999),
    "=": (700, 699, 699), "\\=": (700, 699, 699), "==": (700, 699, 699),
    "\\==": (700, 699, 699), "@<": (700, 699, 699), "@>": (700, 699, 699),
    "@=<": (700, 699, 699), "@>=": (700, 699, 699), "=..": (700, 699, 699),
    "is": (700, 699, 699), "=:=": (700, 699, 699), "=\\=": (700, 699, 699),
    "<": (700, 699, 699), ">": (700, 699, 699), "=<": (700, 699, 699), ">=": (700, 699, 699),
    "+": (500, 500, 499), "-": (500, 500, 499), "/\\": (500, 500, 499), "\\/": (500, 500, 499),
    "*": (400, 400, 399), "/": (400, 400, 399), "//": (400, 400, 399), "mod": (400, 400, 399),
    "rem": (400, 400, 399), "<<": (400, 400, 399), ">>": (400, 400, 399),
    "**": (200, 199, 199), "^": (200, 199, 200),
}
_PREFIX = {"-": (200, 200), "\\+": (900, 900), "+": (200, 200), "\\": (200, 200)}


def format_atom(name: str, quoted: bool = False) -> str:
    """An atom as ProbLog writes it: quoted only where needed (or written so)."""
    if not quoted and (
        _PLAIN_ATOM.match(name) or _SYMBOL_ATOM.match(name) or name in _SOLO_ATOMS
    ):
        return name
    escaped = name.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n")
    return f"'{escaped}'"


def format_term(term: Term_) -> str:
    """A term as ProbLog prints it: ``f(a,b)``, ``[a, b]``, ``X-Y``, ``'it\\'s'``."""
    out: list[str] = []
    # Work items: a term to print with the maximum priority its context allows,
    # or a literal string.
    stack: list[tuple[Term_, int] | str] = [(term, 1200)]
    while stack:
        item = stack.pop()
        if type(item) is str:
            out.append(item)
            continue
        t, max_priority = item
        if type(t) is not Term:
            out.append(str(t))
        elif not t.args:
            out.append(format_atom(t.functor, t.quoted))
        else:
            stack.extend(reversed(_format_compound(t, max_priority)))
    return "".join(out)


def _format_compound(t: Term, max_priority: int) -> list[tuple[Term_, int] | str]:
    name, args = t.functor, t.args
    if name == "." and len(args) == 2:
        return _format_list(t)
    if len(args) == 2 and name in _INFIX and not t.quoted:
        priority, left, right = _INFIX[name]
        if name == ",":
            sep = ", "
        elif name[0].isalpha() or name in (":-", "->", "::"):
            sep = f" {name} "
        else:  # keep symbol characters of the operator and its right operand apart
            sep = name + " " if _starts_with_symbol(args[1]) else name
        parts = [_operand(args[0], left), sep, _operand(args[1], right)]
        return ["(", *parts, ")"] if priority > max_priority else parts
    if len(args) == 1 and name in _PREFIX and not t.quoted:
        priority, arg_max = _PREFIX[name]
        arg = args[0]
        plain = type(arg) is Var or (type(arg) is Term and _PLAIN_ATOM.match(arg.functor)
                                     and (not arg.args or arg.functor not in _INFIX))
        parts = [name if plain else name + " ", _operand(arg, arg_max)]
        return ["(", *parts, ")"] if priority > max_priority else parts
    parts: list[tuple[Term_, int] | str] = [format_atom(name, t.quoted) + "("]
    for i, arg in enumerate(args):
        if i:
            parts.append(",")
        parts.append((arg, 999))
    parts.append(")")
    return parts


def _is_operator_atom(term: Term_) -> bool:
    return type(term) is Term and not term.args and not term.quoted and (
        term.functor in _INFIX or term.functor in _PREFIX or term.functor in (",", "|"))


def _operand(term: Term_, max_priority: int) -> tuple[Term_, int] | str:
    """An operator's argument; an operator atom there is bracketed: ``(-)=a``."""
    if _is_operator_atom(term):
        return "(" + format_atom(term.functor) + ")"
    return (term, max_priority)


def _starts_with_symbol(term: Term_) -> bool:
    if type(term) is Number:
        return term.value < 0 or str(term.value).startswith("-")
    return (type(term) is Term and len(term.args) == 1 and term.functor in _PREFIX
            and not term.quoted)


def _format_list(t: Term) -> list[tuple[Term_, int] | str]:
    items, tail = list_items(t)
    parts: list[tuple[Term_, int] | str] = ["["]
    for i, item in enumerate(items):
        if i:
            parts.append(", ")
        parts.append((item, 999))
    if tail != NIL:
        parts.extend(["|", (tail, 999)])
    parts.append("]")
    return parts
