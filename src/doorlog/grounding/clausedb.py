"""The clause database: parsed clause terms sorted into the kinds grounding needs.

ProbLog's clause forms map to ``Clause`` records:

==============================  ==========  =====================================
text                            kind        meaning
==============================  ==========  =====================================
``h :- b.`` / ``h.``            ``RULE``    deterministic
``p::h.``                       ``FACT``    one independent choice per ground call
``p::h :- b.``                  ``PRULE``   one choice per ground body instance
``p1::h1; p2::h2 :- b.``        ``AD``      one clause per head, sharing a group
==============================  ==========  =====================================

Probabilities stay terms until grounding, because they may be arithmetic
(``1/3::d``) or bound by the body (``P::a(P) :- w(P)``).  A learnable
annotation ``t(_)`` / ``t(0.3)`` is kept as such for the learner.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path

from doorlog.errors import DoorlogError, InvalidFileError, Location, ParseError
from doorlog.terms import TRUE, Term, Term_, Var, list_items, variables

LIBRARY = Path(__file__).resolve().parent.parent / "library"


class Kind(enum.Enum):
    RULE = "rule"
    FACT = "fact"
    PRULE = "probabilistic rule"
    AD = "annotated disjunction"


@dataclass(eq=False)
class Clause:
    head: Term
    body: Term_
    kind: Kind
    index: int
    """Position in the program: identifies the clause's random choices."""
    probability: Term_ | None = None
    group: int | None = None
    """For AD heads: the index shared by all heads of the disjunction."""
    head_position: int = 0
    location: Location | None = None
    source: Term_ = TRUE
    """The whole source clause; its variables identify a ground instance's choice."""
    template: Term = field(init=False)
    """Head, body, probability and the source's variables in one term, renamed at once."""

    def __post_init__(self) -> None:
        prob = self.probability if self.probability is not None else TRUE
        key_vars = variables(Term("$", (self.source, self.head, self.body, prob)))
        self.template = Term("$clause", (self.head, self.body, prob, Term("$", tuple(key_vars))))


def is_learnable(probability: Term_ | None) -> bool:
    return type(probability) is Term and probability.functor == "t" and probability.arity == 1


class ClauseDB:
    """Clauses by predicate, with first-argument indexing for large predicates."""

    INDEX_THRESHOLD = 8

    def __init__(self) -> None:
        self.clauses: list[Clause] = []
        self._by_key: dict[tuple[str, int], list[Clause]] = {}
        self._index: dict[tuple[str, int], dict[Term_, list[Clause]] | None] = {}
        self._ad_count = 0
        self.loaded: set[Path] = set()

    def __contains__(self, key: tuple[str, int]) -> bool:
        return key in self._by_key

    def add(self, head: Term, body: Term_, kind: Kind, probability: Term_ | None = None,
            group: int | None = None, head_position: int = 0,
            location: Location | None = None, source: Term_ = TRUE) -> Clause:
        clause = Clause(head, body, kind, len(self.clauses), probability, group,
                        head_position, location, source)
        self.clauses.append(clause)
        self._by_key.setdefault(head.key, []).append(clause)
        self._index.pop(head.key, None)
        return clause

    def new_group(self) -> int:
        self._ad_count += 1
        return self._ad_count - 1

    def matching(self, goal: Term) -> list[Clause]:
        """The clauses whose head may unify with ``goal`` (first-argument filter)."""
        clauses = self._by_key.get(goal.key, [])
        if len(clauses) < self.INDEX_THRESHOLD or not goal.args:
            return clauses
        first = goal.args[0]
        if type(first) is Var or (type(first) is Term and first.args):
            return clauses
        index = self._first_arg_index(goal.key, clauses)
        return index.get(first, index[None])

    def _first_arg_index(self, key, clauses: list[Clause]) -> dict:
        index = self._index.get(key)
        if index is None:
            open_clauses = [c for c in clauses if not _indexable(c.head.args[0])]
            groups: dict[Term_, list[Clause]] = {}
            for c in clauses:
                if _indexable(c.head.args[0]):
                    groups.setdefault(c.head.args[0], []).append(c)
            index = {arg: sorted(group + open_clauses, key=lambda d: d.index)
                     if open_clauses else group for arg, group in groups.items()}
            index[None] = open_clauses
            self._index[key] = index
        return index


def _indexable(arg: Term_) -> bool:
    return type(arg) is not Var and not (type(arg) is Term and arg.args)


# --- loading parsed clauses ----------------------------------------------------


def load_clauses(db: ClauseDB, clauses: list[Term_], folder: Path | None) -> None:
    """Add parsed clause terms to ``db``, executing the load directives."""
    for term in clauses:
        if type(term) is not Term:
            raise DoorlogError(f"Not a clause: {term}", getattr(term, "location", None))
        if term.functor == ":-" and term.arity == 1:
            _directive(db, term.args[0], folder, term.location)
        elif term.functor == ":-" and term.arity == 2:
            _add_clause(db, term.args[0], term.args[1], term.location)
        else:
            _add_clause(db, term, TRUE, term.location)


def _add_clause(db: ClauseDB, head: Term_, body: Term_, location: Location | None) -> None:
    if type(head) is Term and head.functor == "::" and head.arity == 2:
        prob, atom = head.args
        _check_head(atom, location)
        kind = Kind.FACT if body == TRUE else Kind.PRULE
        db.add(atom, body, kind, prob, location=location)
    elif type(head) is Term and head.functor == ";" and head.arity == 2:
        _add_disjunction(db, head, body, location)
    else:
        _check_head(head, location)
        db.add(head, body, Kind.RULE, location=location)


def _add_disjunction(db: ClauseDB, head: Term, body: Term_, location: Location | None) -> None:
    heads = _disjuncts(head)
    group = db.new_group()
    for position, choice in enumerate(heads):
        if not (type(choice) is Term and choice.functor == "::" and choice.arity == 2):
            raise ParseError(f"Annotated disjunction head without probability: {choice}",
                             location)
        prob, atom = choice.args
        _check_head(atom, location)
        db.add(atom, body, Kind.AD, prob, group, position, location, Term(";", (head, body)))


def _disjuncts(term: Term_) -> list[Term_]:
    result = []
    while type(term) is Term and term.functor == ";" and term.arity == 2:
        result.append(term.args[0])
        term = term.args[1]
    result.append(term)
    return result


def _check_head(head: Term_, location: Location | None) -> None:
    if type(head) is not Term:
        raise DoorlogError(f"Invalid clause head: {head}", location)


def _directive(db: ClauseDB, goal: Term_, folder: Path | None, location) -> None:
    if type(goal) is Term and goal.functor == "use_module" and goal.arity == 1:
        _use_module(db, goal.args[0], folder, location)
    elif type(goal) is Term and goal.functor == "consult" and goal.arity == 1:
        for target in list_items(goal.args[0])[0] or [goal.args[0]]:
            _consult(db, _resolve(target, folder, location), location)
    elif type(goal) is Term and goal.functor == "." and goal.arity == 2:
        for target in list_items(goal)[0]:
            _consult(db, _resolve(target, folder, location), location)
    else:
        raise DoorlogError(f"Unsupported directive :- {goal}", location)


def _use_module(db: ClauseDB, spec: Term_, folder: Path | None, location) -> None:
    if type(spec) is Term and spec.functor == "library" and spec.arity == 1:
        name = str(spec.args[0]).strip("'")
        path = LIBRARY / f"{name}.pl"
        if not path.exists():
            raise DoorlogError(f"Unknown library '{name}'", location)
        _consult(db, path, location)
    else:
        _consult(db, _resolve(spec, folder, location), location)


def _resolve(target: Term_, folder: Path | None, location) -> Path:
    name = target.value if hasattr(target, "value") else getattr(target, "functor", None)
    if not isinstance(name, str):
        raise DoorlogError(f"Not a file name: {target}", location)
    path = Path(name)
    if not path.is_absolute():
        path = (folder or Path.cwd()) / path
    if not path.exists() and path.suffix != ".pl":
        path = path.with_name(path.name + ".pl")
    return path


def _consult(db: ClauseDB, path: Path, location) -> None:
    path = path.resolve()
    if path in db.loaded:
        return
    db.loaded.add(path)
    from doorlog.parser import parse_program  # the parser sits upstream of grounding

    load_clauses(db, parse_program(read_source(path, location), str(path)), path.parent)


def read_source(path: Path, location: Location | None = None) -> str:
    """A program file's text, with a clear error for missing or non-UTF-8 files."""
    try:
        return path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InvalidFileError(f"No such file: '{path}'", location) from None
    except UnicodeDecodeError as err:
        raise InvalidFileError(
            f"File '{path}' is not UTF-8 text (byte {err.start})", location) from None
    except OSError as err:
        raise InvalidFileError(f"Cannot read '{path}': {err.strerror}", location) from None
