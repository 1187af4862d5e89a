"""Tokenizer: program text to a flat list of tokens with line and column.

The token shapes are regular expressions joined into one alternation, so the
hot loop is a single compiled expression scanned with ``finditer``.  (An
earlier version built them as pyparsing expressions; its scanning costs
several microseconds a token, and importing it alone took longer than
ProbLog needs to answer a small program.)

Two ProbLog conventions shape the tokens:

- A clause ends at ``.`` followed by layout, ``%`` or the end of the text.
- A run of symbol characters that is not itself a known operator but is a
  known operator glued to prefix operators is split (``X=-1``, see
  ``doorlog.operators.split_symbols``).

Errors do not stop the scan at once: the bad spot becomes an ``ERROR`` token
carrying the exception, so the reader reports faults in text order, as
ProbLog does (it tokenizes lazily, clause by clause).
"""

from __future__ import annotations

import re

from doorlog.errors import Location, ParseError, UnmatchedCharacter
from doorlog.operators import KNOWN_SYMBOLS, split_symbols

# Token kinds.
NAME = 0  # unquoted atom: letters, symbol run or solo character
QNAME = 1  # quoted atom
VAR = 2
NUM = 3
STR = 4
PUNCT = 5  # ( ) [ ] { } , |
END = 6  # the '.' that ends a clause
ERROR = 7  # a lexical error, raised when the reader reaches it


class Token:
    """One token: what it is, where it is, and whether '(' follows at once."""

    __slots__ = ("kind", "value", "text", "start", "end", "line", "column", "functional")

    def __init__(self, kind: int, value: object, text: str, start: int, end: int, line: int,
                 column: int):
        self.kind = kind
        self.value = value
        self.text = text
        self.start = start
        self.end = end
        self.line = line
        self.column = column
        self.functional = False

    def __repr__(self) -> str:
        return f"Token({self.kind}, {self.text!r}, {self.line}:{self.column})"


# An escape: \xHEX\ or \OCTAL\ (ISO), else a backslash and any one character.
_ESCAPE = r"\\(?:x[0-9a-fA-F]+\\|[0-7]+\\|.)"
_SYMBOL_CHARS = r"[+\-*\\^<>=~:?@#&$]"

# Each token shape; order is priority in the alternation.
_SHAPES: list[tuple[str, str]] = [
    ("layout", r"\s+"),
    ("line_comment", r"%[^\n]*"),
    ("block_comment", r"/\*.*?\*/"),
    ("open_comment", r"/\*"),
    ("char_code", rf"0'(?:''|{_ESCAPE}|[^\\\n])"),
    ("based_int", r"0(?:x[0-9a-fA-F]+|o[0-7]+|b[01]+)"),
    ("float", r"\d+\.\d+(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+|\.\d+(?:[eE][+-]?\d+)?"),
    ("int", r"\d+"),
    ("var", r"[_A-Z]\w*"),
    ("name", r"[a-z]\w*"),
    ("word", r"[^\W\d_]\w*"),  # starting with a letter beyond ASCII: by its case
    ("quoted", rf"'(?:[^'\\]|{_ESCAPE})*'"),
    ("string", rf'"(?:[^"\\]|{_ESCAPE})*"'),
    ("open_quote", r"['\"]"),
    ("solo", r"\[\]|\{\}|[!;]"),
    ("punct", r"[()\[\]{},|]"),
    ("symbol", rf"(?:=\.\.|{_SYMBOL_CHARS}|\.(?!\d)|/(?!\*))+"),
    ("other", r"."),
]

_SCAN = re.compile("|".join(f"(?P<{name}>{shape})" for name, shape in _SHAPES), re.DOTALL)


_ESCAPES = {
    "n": "\n", "t": "\t", "r": "\r", "a": "\a", "b": "\b", "f": "\f", "v": "\v",
    "0": "\0", "e": "\x1b", "s": " ", "\\": "\\", "'": "'", '"': '"', "`": "`", "\n": "",
}
_ESCAPE_RE = re.compile(_ESCAPE.replace("(?:", "(", 1), re.DOTALL)


def location_of(text: str, offset: int, file: str | None = None) -> Location:
    """The 1-based line and column of a character offset (len(text) = just past the end)."""
    line = text.count("\n", 0, offset) + 1
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return Location(line, column, file)


def source_line(text: str, line: int) -> str:
    """The text of a 1-based line, for ``ParseError.caret()``."""
    lines = text.split("\n")
    return lines[line - 1].rstrip("\r") if 0 < line <= len(lines) else ""


def make_error(
    text: str, message: str, offset: int, file: str | None, cls: type[ParseError] = ParseError
) -> ParseError:
    """A parse error located at a character offset of ``text``."""
    where = location_of(text, offset, file)
    return cls(message, where, source_line(text, where.line))


def printable(text: str) -> str:
    """``text`` for a one-line message: control characters escaped (``\\n``)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def unescape(body: str) -> str | None:
    """The value of a quoted atom or string body; None if a character code is out of
    range.  An escape Prolog does not define (``\\q``) stays as written, as in ProbLog."""
    if "\\" not in body:
        return body
    bad = False

    def replace(match: re.Match[str]) -> str:
        nonlocal bad
        code = match.group(1)
        if len(code) > 1:
            number = int(code[1:-1], 16) if code[0] == "x" else int(code[:-1], 8)
            if number > 0x10FFFF:
                bad = True
                return ""
            return chr(number)
        return _ESCAPES.get(code, match.group(0))

    value = _ESCAPE_RE.sub(replace, body)
    return None if bad else value


class _Scanner:
    """One pass over a text; builds the token list."""

    def __init__(self, text: str, file: str | None):
        self.text = text
        self.file = file
        self.tokens: list[Token] = []
        self.line = 1
        self.line_start = 0

    def add(self, kind: int, value: object, start: int, end: int) -> Token:
        token = Token(
            kind, value, self.text[start:end], start, end, self.line, start - self.line_start + 1
        )
        self.tokens.append(token)
        return token

    def error(self, message: str, start: int, cls: type[ParseError] = ParseError) -> None:
        exc = make_error(self.text, message, start, self.file, cls)
        self.add(ERROR, exc, start, start)

    def newlines(self, start: int, end: int) -> None:
        count = self.text.count("\n", start, end)
        if count:
            self.line += count
            self.line_start = self.text.rfind("\n", start, end) + 1

    def run(self) -> list[Token]:
        text = self.text
        begin = 0
        if text.startswith("#!"):
            begin = text.find("\n") if "\n" in text else len(text)
        for match in _SCAN.finditer(text, begin):
            kind = match.lastgroup
            start, end = match.span()
            if kind == "layout" or kind == "block_comment":
                self.newlines(start, end)
            elif kind == "line_comment":
                pass
            elif kind == "name" or kind == "solo":
                self.add(NAME, match.group(), start, end)
            elif kind == "var":
                self.add(VAR, match.group(), start, end)
            elif kind == "word":
                self.add(VAR if text[start].isupper() else NAME, match.group(), start, end)
            elif kind == "int" and end - start < 4000:
                self.add(NUM, int(match.group()), start, end)
            elif kind == "punct":
                self.add(PUNCT, match.group(), start, end)
            elif kind == "symbol":
                self.symbol(match.group(), start, end)
            elif not self.other(kind, match.group(), start, end):
                break
        return self.tokens

    def other(self, kind: str | None, lexeme: str, start: int, end: int) -> bool:
        """The rarer token shapes; False when the scan must stop at an error."""
        if kind == "int":
            self.error("Integer too long", start)
            return False
        if kind == "float":
            value = float(lexeme)
            if value == float("inf"):
                self.error(f"Number out of range: {lexeme}", start)
                return False
            self.add(NUM, value, start, end)
        elif kind == "based_int":
            self.add(NUM, int(lexeme[2:], {"x": 16, "o": 8, "b": 2}[lexeme[1]]), start, end)
        elif kind == "char_code":
            self.char_code(lexeme, start, end)
        elif kind == "quoted" or kind == "string":
            self.quoted(kind, lexeme, start, end)
        elif kind == "open_quote" or kind == "open_comment":
            self.error(f"Unmatched character '{lexeme}'", start, UnmatchedCharacter)
            return False
        else:
            shown = lexeme if lexeme.isprintable() else repr(lexeme)
            self.error(f"Unexpected character '{shown}'", start)
            return False
        return True

    def char_code(self, lexeme: str, start: int, end: int) -> None:
        body = lexeme[2:]
        value = "'" if body == "''" else unescape(body)
        if not value or len(value) != 1:
            self.error(f"Invalid character code {lexeme}", start)
        else:
            self.add(NUM, ord(value), start, end)

    def quoted(self, kind: str, lexeme: str, start: int, end: int) -> None:
        value = unescape(lexeme[1:-1])
        if value is None:
            self.error(f"Character code out of range in {printable(lexeme)}", start)
        elif kind == "string":
            self.add(STR, value, start, end)
        else:
            token = self.add(QNAME, value, start, end)
            token.functional = end < len(self.text) and self.text[end] == "("
        self.newlines(start, end)

    def symbol(self, run: str, start: int, end: int) -> None:
        """A run of symbol characters: maybe a clause end, maybe several operators."""
        text = self.text
        ends_clause = run[-1] == "." and (run == "." or run not in KNOWN_SYMBOLS) and (
            end == len(text) or text[end].isspace() or text[end] == "%"
            or text.startswith("/*", end)
        )
        if ends_clause:
            run = run[:-1]
        pos = start
        for piece in split_symbols(run):
            self.add(NAME, piece, pos, pos + len(piece))
            pos += len(piece)
        if ends_clause:
            self.add(END, ".", pos, pos + 1)


def _mark_functional(tokens: list[Token], text: str) -> None:
    """Flag names that a '(' follows at once: they are functors, not operators."""
    size = len(text)
    for token in tokens:
        if token.kind == NAME and token.end < size and text[token.end] == "(":
            token.functional = True


def tokenize(text: str, file: str | None = None) -> list[Token]:
    """All tokens of ``text``; a lexical error becomes a final ``ERROR`` token."""
    tokens = _Scanner(text, file).run()
    _mark_functional(tokens, text)
    return tokens


