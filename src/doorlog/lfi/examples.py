"""Training examples (partial interpretations) in ProbLog's evidence format.

A file holds one example per block of ``evidence(Atom, true).`` /
``evidence(Atom, false).`` / ``evidence(Atom).`` clauses; blocks are
separated by lines starting with ``---``.  Atoms an example does not mention
are unobserved in it.  From Python, an example is a mapping from atoms (text
or terms) to booleans.

>>> [e.observations for e in parse_examples("evidence(a, true).\\n---\\nevidence(b).")]
[((a, True),), ((b, True),)]
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from doorlog.errors import DoorlogError, InconsistentEvidenceError, InvalidFileError, Location
from doorlog.parser import parse_program, parse_term
from doorlog.terms import Term, Term_, is_ground

VALUES = {"true": True, "false": False}


@dataclass(frozen=True)
class Skipped:
    """An example left out because it has probability 0 under the model."""

    example: str
    """Its name: ``file:line`` or ``example N``."""
    reason: str
    """Which observation makes it impossible, e.g. ``\\+d has probability 0 given a``."""


def impossible_example(name: str, why: str, strict: bool) -> Skipped:
    """An example of probability 0: skipped, or under ``strict`` an error."""
    if strict:
        raise InconsistentEvidenceError(f"Example {name} is impossible: {why}")
    return Skipped(name, why)


@dataclass(frozen=True)
class Example:
    """One interpretation: observed atoms with their truth values."""

    observations: tuple[tuple[Term, bool], ...]
    name: str
    """Where it comes from, for messages: ``file:line`` or ``example 3``."""
    weight: float = 1.0
    """How many times it was observed: n identical examples may be given once."""
    locations: tuple[Location | None, ...] = ()
    """Where each observation is written (empty for examples given in Python)."""

    def location_of(self, atom: Term) -> Location | None:
        """Where the example observes ``atom`` (None if it is not known)."""
        for (observed, _), location in zip(self.observations, self.locations, strict=False):
            if observed == atom:
                return location
        return None


def read_examples(path: str | Path) -> list[Example]:
    """The examples of an evidence file (see the module docstring)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InvalidFileError(f"Cannot read examples file {path}: {error}") from None
    return parse_examples(text, str(path))


def parse_examples(text: str, file: str | None = None) -> list[Example]:
    atoms: dict[str, Term] = {}
    found = (block_example(first, lines, atoms, file) for first, lines in _blocks(text.split("\n")))
    return [example for example in found if example is not None]


def block_example(first_line: int, lines: list[str], atoms: dict[str, Term],
                  file: str | None) -> Example | None:
    """The example of one block starting at (0-based) ``first_line``; None if empty.

    ``atoms`` memoises atom texts across the blocks of one file."""
    quick = _quick_block(lines, atoms, first_line, file)
    if quick is not None:
        observations, locations = quick
        return Example(observations, f"{file or 'examples'}:{locations[0].line}",
                       locations=locations) if observations else None
    # Parse the block at its own lines, so positions in errors are the file's.
    terms = parse_program("\n" * first_line + "\n".join(lines), file)
    if not terms:
        return None
    line = terms[0].location.line if getattr(terms[0], "location", None) else 1
    return Example(tuple(_observation(t) for t in terms), f"{file or 'examples'}:{line}",
                   locations=tuple(getattr(t, "location", None) for t in terms))


PLAIN_LINE = re.compile(r"\s*evidence\((.+),\s*(true|false)\s*\)\s*\.\s*")


def _quick_block(lines: list[str], atoms: dict[str, Term], first_line: int, file: str | None):
    """(observations, their locations) of a block of plain ``evidence(atom,
    true|false).`` lines starting at line index ``first_line``, with each atom
    parsed once per file; None if any line needs the full parser (which then
    also reports errors)."""
    observations = []
    locations = []
    for number, line in enumerate(lines):
        stripped = line.strip()
        if not stripped or stripped.startswith("%"):
            continue
        match = PLAIN_LINE.fullmatch(line)
        if match is None:
            return None
        text = match[1].strip()
        atom = atoms.get(text)
        if atom is None:
            try:
                atom = parse_term(text)
            except DoorlogError:
                return None
            if type(atom) is not Term or not is_ground(atom):
                return None
            atoms[text] = atom
        observations.append((atom, match[2] == "true"))
        locations.append(Location(first_line + number + 1, len(line) - len(line.lstrip()) + 1,
                                  file))
    return tuple(observations), tuple(locations)


def _blocks(lines: list[str]) -> list[tuple[int, list[str]]]:
    """(index of the first line, lines) of each block between ``---`` lines."""
    blocks, start = [], 0
    for number, line in enumerate(lines):
        if line.startswith("---"):
            blocks.append((start, lines[start:number]))
            start = number + 1
    blocks.append((start, lines[start:]))
    return blocks


def _observation(term: Term_) -> tuple[Term, bool]:
    location = getattr(term, "location", None)
    if not (type(term) is Term and term.functor == "evidence" and term.arity in (1, 2)):
        raise DoorlogError(f"Expected evidence(Atom, true|false) in an example, not {term}",
                           location)
    atom, value = term.args[0], True
    if term.arity == 2:
        if str(term.args[1]) not in VALUES:
            raise DoorlogError(f"Evidence value must be true or false, not {term.args[1]}",
                               location)
        value = VALUES[str(term.args[1])]
    elif type(atom) is Term and atom.functor in ("\\+", "not") and atom.arity == 1:
        atom, value = atom.args[0], False
    return _checked_atom(atom, location), value


def _checked_atom(atom: Term_, location: Location | None) -> Term:
    if type(atom) is not Term or not is_ground(atom):
        raise DoorlogError(f"An observed atom must be a ground atom, not {atom}", location)
    return atom


def _numpy_bool(value: object) -> bool:
    """Whether ``value`` is numpy's boolean scalar (numpy not imported: it cannot be)."""
    numpy = sys.modules.get("numpy")
    return numpy is not None and isinstance(value, numpy.bool_)


def examples_from_mappings(items: Iterable[Mapping[str | Term, bool]]) -> list[Example]:
    """Examples given in Python: one mapping from atom to truth value per example.

    A value is a ``bool`` or numpy's boolean scalar (what a pandas row of a
    boolean column holds); anything else, 0 and 1 included, is an error
    rather than a guess at its truth."""
    examples = []
    parsed: dict[str, Term_] = {}  # examples repeat their atoms: parse each text once
    for number, mapping in enumerate(items, start=1):
        observations = []
        for atom, value in mapping.items():
            if isinstance(atom, str) and atom not in parsed:
                parsed[atom] = parse_term(atom)
            term = parsed[atom] if isinstance(atom, str) else atom
            if not isinstance(value, bool) and not _numpy_bool(value):
                raise DoorlogError(f"Example {number}: the value of {atom} must be True or "
                                   f"False, not {value!r}")
            observations.append((_checked_atom(term, None), bool(value)))
        examples.append(Example(tuple(observations), f"example {number}"))
    return examples
