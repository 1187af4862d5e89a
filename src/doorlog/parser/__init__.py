"""Reading ProbLog program text into doorlog terms.

``parse_program`` returns the clauses of a program; ``parse_term`` reads one
term for the Python API.  Bad text raises ``doorlog.errors.ParseError`` (or its
subclass ``UnmatchedCharacter``), located at the offending token; anything
else that escapes is a bug in the parser, and is not disguised as bad input.
"""

from __future__ import annotations

from doorlog.errors import ParseError
from doorlog.parser.lexer import END, ERROR, Token, make_error, tokenize
from doorlog.parser.reader import Reader, describe
from doorlog.terms import Term, Term_

__all__ = ["parse_program", "parse_term", "ParseError"]


def parse_program(text: str, file: str | None = None) -> list[Term_]:
    """The clauses of ``text``: facts, ``:-``/2 rules and ``:-``/1 directives.

    Each clause term is located at its first token.
    """
    try:
        return _parse_clauses(text, file)
    except RecursionError:
        raise ParseError("Term nesting too deep") from None


def parse_term(text: str) -> Term_:
    """One term; the final '.' may be left out."""
    try:
        return _parse_one(text)
    except RecursionError:
        raise ParseError("Term nesting too deep") from None


def _parse_clauses(text: str, file: str | None) -> list[Term_]:
    tokens = tokenize(text, file)
    reader = Reader(text, tokens, file)
    clauses = []
    start = 0
    while start < len(tokens):
        end = reader.clause_end(start)
        clause = reader.read(start)
        first = tokens[start]
        if type(clause) is not Term:
            raise reader.error(f"Expected a clause, found {describe(first)}", first)
        clause.location = reader.location(first)
        clauses.append(clause)
        start = end + 1
    return clauses


def _parse_one(text: str) -> Term_:
    tokens = tokenize(text)
    if not tokens or tokens[-1].kind not in (END, ERROR):
        line = text.count("\n") + 1
        column = len(text) - (text.rfind("\n") + 1) + 1
        tokens.append(Token(END, ".", "", len(text), len(text), line, column))
    reader = Reader(text, tokens)
    if tokens[0].kind == END and not tokens[0].text:
        raise make_error(text, "Expected a term, found end of input", len(text), None)
    end = reader.clause_end(0)
    term = reader.read(0)
    if end != len(tokens) - 1:
        extra = tokens[end + 1]
        if extra.kind == ERROR:
            raise extra.value
        raise reader.error(f"Unexpected {describe(extra)} after the term", extra)
    return term
