"""Operator-precedence reader: tokens to doorlog terms, without recursion.

The reader is a shunting-yard parser over Prolog priorities.  Every open
bracket pushes a *frame* (its own operator and operand stacks) and every close
pops one, so nesting depth, right-associative chains (``a :- b1, ..., bN``)
and long lists cost heap, not Python stack.

Reading rules worth knowing:

- A name directly followed by ``(`` is a functor (``-(1)``, ``\\+(a)``); with
  layout between it is an operator (``- (1)`` is prefix minus on ``(1)``).
- ``-`` followed by a number, where a term is expected, is a negative
  literal (``X is -7 // 2``, and ``- 1`` as in ProbLog); ``3-1`` and ``3 - 1``
  are subtraction, ``-(1)`` is the compound.
- A prefix operator followed by something that cannot start a term (``f(-)``,
  ``X = (+)``, ``- = x``) is an atom; so is an infix operator in operand
  position (``maplist(=, L1, L2)``).
- Quoted atoms are never operators (as in ProbLog).
- Arguments are terms of priority 999 at most, as in ISO Prolog and ProbLog:
  ``f(a :- b)`` and ``f(:- b)`` are errors, ``f((a :- b))`` reads.  List
  elements may have any priority (``[a :- b]``), as ProbLog and SWI-Prolog
  read them.
- Infix terms are located at their operator, as ProbLog locates them.
"""

from __future__ import annotations

from doorlog.errors import Location, ParseError, UnmatchedCharacter
from doorlog.operators import INFIX, PREFIX
from doorlog.parser.lexer import END, ERROR, NAME, NUM, PUNCT, QNAME, STR, VAR, Token, make_error
from doorlog.terms import Number, String, Term, Term_, Var, reads_unquoted

# Frame kinds.
CLAUSE = 0
PAREN = 1
ARGS = 2
LIST = 3
CURLY = 4

AGGREGATE = "$aggregate"
"""The functor the reader gives ProbLog's aggregate terms (``avg<X>``)."""
ARGUMENT_PRIORITY = 999
"""The highest priority of an argument or list element without brackets."""

_CLOSER = {"(": ")", "[": "]", "{": "}"}
_CLOSES = {")": PAREN, "]": LIST, "}": CURLY}
_OPERAND_KINDS = frozenset((NUM, VAR, STR, QNAME))


class _Frame:
    """One bracket level: pending operators and operands, collected items."""

    __slots__ = ("kind", "opener", "ops", "operands", "items", "in_tail")

    def __init__(self, kind: int, opener: Token):
        self.kind = kind
        self.opener = opener
        self.ops: list[tuple] = []  # (priority, left_max, right_max, token, is_prefix)
        self.operands: list[tuple[Term_, int]] = []  # (term, priority)
        self.items: list[Term_] = []
        self.in_tail = False


def describe(token: Token) -> str:
    """A token as error messages name it."""
    kind = token.kind
    if kind == END:
        return "end of clause '.'" if token.text else "end of input"
    if kind == VAR:
        return f"variable {token.text}"
    if kind == NUM:
        return f"number {token.text}"
    if kind == STR:
        return f"string {token.text}"
    if kind == QNAME:
        return f"atom {token.text}"
    if kind == NAME and token.text[0].isalpha():
        return f"atom '{token.text}'"
    return f"'{token.text}'"


class Reader:
    """Reads clauses from one token list; ``read(i)`` parses the clause at token i."""

    def __init__(self, text: str, tokens: list[Token], file: str | None = None):
        self.text = text
        self.tokens = tokens
        self.file = file

    # --- errors and locations ------------------------------------------------

    def error(self, message: str, token: Token, cls: type[ParseError] = ParseError) -> ParseError:
        return make_error(self.text, message, token.start, self.file, cls)

    def location(self, token: Token) -> Location:
        return Location(token.line, token.column, self.file)

    # --- clause boundaries ---------------------------------------------------

    def clause_end(self, start: int) -> int:
        """Index of the END token of the clause at ``start``, brackets checked.

        Bracket faults are found before any operator fault, and an unended
        final clause is "Incomplete" whatever its brackets, as in ProbLog.
        """
        tokens = self.tokens
        stack: list[Token] = []
        fault: ParseError | None = None
        for index in range(start, len(tokens)):
            token = tokens[index]
            kind = token.kind
            if kind == PUNCT:
                value = token.value
                if value in _CLOSER:
                    stack.append(token)
                elif value in _CLOSES:
                    if stack and _CLOSER[stack[-1].value] == value:
                        stack.pop()
                    elif fault is None:
                        fault = self.error(f"Unmatched character '{value}'", token,
                                           UnmatchedCharacter)
            elif kind == END:
                if fault is not None:
                    raise fault
                if stack:
                    raise self.error(f"Unmatched character '{stack[-1].value}'", stack[-1],
                                     UnmatchedCharacter)
                if index == start:
                    raise self.error("Empty statement found", token)
                return index
            elif kind == ERROR:
                raise token.value
        raise make_error(self.text, "Incomplete statement", len(self.text), self.file)

    # --- the reader proper -------------------------------------------------

    def read(self, start: int) -> Term_:
        """The term from token ``start`` up to its END (which must exist)."""
        state = _ReadState(self, start)
        return state.run()


class _ReadState:
    """The stacks and position of one clause being read."""

    def __init__(self, reader: Reader, start: int):
        self.reader = reader
        self.tokens = reader.tokens
        self.k = start
        self.frames = [_Frame(CLAUSE, reader.tokens[start])]
        self.expect_operand = True
        self.variables: dict[str, Var] = {}

    def run(self) -> Term_:
        tokens = self.tokens
        while True:
            token = tokens[self.k]
            if self.expect_operand:
                self.operand(token)
            elif token.kind == END:
                return self.finish(token)
            else:
                self.after_operand(token)

    # --- operand position ----------------------------------------------------

    def push(self, term: Term_, advance: int = 1) -> None:
        self.frames[-1].operands.append((term, 0))
        self.k += advance
        self.expect_operand = False

    def operand(self, token: Token) -> None:
        kind = token.kind
        if kind == NUM:
            self.push(Number(token.value))
        elif kind == VAR:
            self.push(self.variable(token.value))
        elif kind == NAME:
            self.name_operand(token)
        elif kind == QNAME:
            if token.functional:
                self.open(ARGS, token, 2)
            else:
                self.push(self.atom(token))
        elif kind == STR:
            self.push(String(token.value))
        elif kind == PUNCT and token.value in _CLOSER:
            self.bracket_operand(token)
        else:
            raise self.reader.error(f"Expected a term, found {describe(token)}", token)

    def variable(self, name: str) -> Var:
        if name == "_":
            return Var("_")
        var = self.variables.get(name)
        if var is None:
            var = self.variables[name] = Var(name)
        return var

    def atom(self, token: Token, name: str | None = None) -> Term:
        name = token.value if name is None else name
        quoted = token.kind == QNAME and reads_unquoted(name)
        return Term(name, (), quoted, self.reader.location(token))

    def name_operand(self, token: Token) -> None:
        if token.functional:
            self.open(ARGS, token, 2)
            return
        name = token.value
        following = self.tokens[self.k + 1]
        aggregate = self.aggregate_length(token)
        if aggregate:
            self.push(self.aggregate(token), aggregate)
        elif name == "-" and following.kind == NUM:
            self.push(Number(-following.value), 2)
        elif name in PREFIX and _starts_term(following):
            priority, arg_max = PREFIX[name]
            self.frames[-1].ops.append((priority, -1, arg_max, token, True))
            self.k += 1
        else:
            self.push(self.atom(token))

    def aggregate_length(self, token: Token) -> int:
        """How many tokens ``avg<X>`` or ``count<>`` (written without layout) take, or 0."""
        if not token.value[0].isalpha():
            return 0
        after = self.tokens[self.k + 1:self.k + 4]
        if after and after[0].kind == NAME and after[0].text == "<>" \
                and after[0].start == token.end:
            return 2
        if len(after) == 3 and [t.text for t in (after[0], after[2])] == ["<", ">"] \
                and after[1].kind == VAR and all(
                    a.start == b.end for a, b in zip(after, (token, *after[:2]), strict=True)):
            return 4
        return 0

    def aggregate(self, token: Token) -> Term:
        """ProbLog's aggregate head argument ``avg<X>``: ``'$aggregate'(avg, X)``
        (``count<>``: ``'$aggregate'(count, [])``), which the loader rewrites."""
        function = self.atom(token)
        nxt = self.tokens[self.k + 1]
        value = Term("[]") if nxt.text == "<>" else self.variable(self.tokens[self.k + 2].value)
        return Term(AGGREGATE, (function, value), location=self.reader.location(token))

    def bracket_operand(self, token: Token) -> None:
        value = token.value
        following = self.tokens[self.k + 1]
        if value != "(" and following.kind == PUNCT and following.value == _CLOSER[value]:
            self.push(self.atom(token, value + following.value), 2)
        else:
            self.open({"(": PAREN, "[": LIST, "{": CURLY}[value], token, 1)

    def open(self, kind: int, opener: Token, advance: int) -> None:
        self.frames.append(_Frame(kind, opener))
        self.k += advance

    # --- operator position ---------------------------------------------------

    def after_operand(self, token: Token) -> None:
        kind = token.kind
        frame = self.frames[-1]
        if kind == NAME and token.value in INFIX:
            self.shift_infix(frame, token, token.value)
        elif kind == PUNCT:
            value = token.value
            if value == "," and frame.kind in (ARGS, LIST):
                self.separate(frame, token)
            elif value == "|" and frame.kind == LIST:
                self.separate(frame, token)
                frame.in_tail = True
            elif value in _CLOSES:
                self.close(token)
            elif value in INFIX:
                self.shift_infix(frame, token, value)
            else:
                raise self.no_operator(token)
        else:
            raise self.no_operator(token)

    def no_operator(self, token: Token) -> ParseError:
        message = f"Expected an operator, found {describe(token)}"
        if token.kind == NAME and token.value == ".":
            message += " (a clause ends with '.' followed by whitespace)"
        return self.reader.error(message, token)

    def shift_infix(self, frame: _Frame, token: Token, name: str) -> None:
        priority, left_max, right_max = INFIX[name]
        ops = frame.ops
        while ops:
            top = ops[-1]
            if top[0] <= left_max:
                self.reduce(frame)
            elif priority <= top[2]:
                break
            else:
                raise self.clash(token, top[3].value)
        ops.append((priority, left_max, right_max, token, False))
        self.k += 1
        self.expect_operand = True

    def clash(self, token: Token, other: str) -> ParseError:
        return self.reader.error(
            f"Operator priority clash between '{other}' and '{token.value}'", token
        )

    def reduce(self, frame: _Frame) -> None:
        """Apply the topmost pending operator of ``frame`` to its operands."""
        priority, left_max, right_max, token, is_prefix = frame.ops.pop()
        operands = frame.operands
        location = self.reader.location(token)
        right, right_priority = operands.pop()
        if right_priority > right_max:
            raise self.clash(token, _functor(right))
        if is_prefix:
            term = Term(token.value, (right,), location=location)
        else:
            left, left_priority = operands.pop()
            if left_priority > left_max:
                raise self.clash(token, _functor(left))
            term = Term(token.value, (left, right), location=location)
        operands.append((term, priority))

    def reduce_all(self, frame: _Frame) -> Term_:
        while frame.ops:
            self.reduce(frame)
        term, priority = frame.operands.pop()
        if frame.operands:
            raise self.reader.error("Internal parser error: operands left over", frame.opener)
        if priority > ARGUMENT_PRIORITY and frame.kind == ARGS:
            raise self.reader.error(
                f"Operator priority clash: '{_functor(term)}' (priority {priority}) as an "
                f"argument, which takes at most {ARGUMENT_PRIORITY}; write it in brackets",
                frame.opener)
        return term

    def separate(self, frame: _Frame, token: Token) -> None:
        """A ',' or '|' between arguments or list elements."""
        if frame.in_tail:
            raise self.reader.error(f"Expected ']' after the list tail, found {describe(token)}",
                                    token)
        frame.items.append(self.reduce_all(frame))
        self.k += 1
        self.expect_operand = True

    def close(self, token: Token) -> None:
        frame = self.frames.pop()
        expected = _CLOSES[token.value]
        if expected != frame.kind and not (expected == PAREN and frame.kind == ARGS):
            raise self.reader.error(f"Unmatched character '{token.value}'", token,
                                    UnmatchedCharacter)
        term = self.reduce_all(frame)
        self.push(self.build(frame, term))

    def build(self, frame: _Frame, last: Term_) -> Term_:
        """The term a closed frame stands for."""
        kind = frame.kind
        if kind == PAREN:
            return last
        location = self.reader.location(frame.opener)
        if kind == CURLY:
            return Term("{}", (last,), location=location)
        if kind == ARGS:
            frame.items.append(last)
            opener = frame.opener
            quoted = opener.kind == QNAME and reads_unquoted(opener.value)
            return Term(opener.value, tuple(frame.items), quoted, location)
        if frame.in_tail:
            result = last
        else:
            frame.items.append(last)
            result = Term("[]", location=location)
        for item in reversed(frame.items):
            result = Term(".", (item, result), location=location)
        return result

    def finish(self, token: Token) -> Term_:
        if len(self.frames) != 1:
            frame = self.frames[-1]
            char = "(" if frame.kind == ARGS else frame.opener.text
            raise self.reader.error(f"Unmatched character '{char}'", frame.opener,
                                    UnmatchedCharacter)
        return self.reduce_all(self.frames[0])


def _starts_term(token: Token) -> bool:
    """Can ``token`` begin the operand of a prefix operator?"""
    kind = token.kind
    if kind in _OPERAND_KINDS:
        return True
    if kind == PUNCT:
        return token.value in _CLOSER
    if kind == NAME:
        name = token.value
        return token.functional or name not in INFIX or name in PREFIX
    return False


def _functor(term: Term_) -> str:
    return term.functor if type(term) is Term else str(term)
