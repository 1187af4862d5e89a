"""``Program``: the Python entry point, from program text to probabilities.

>>> p = Program.from_string("0.3::rain. 0.6::wind. storm :- rain, wind. query(storm).")
>>> round(p.query()["storm"], 6)
0.18
>>> p.query(["rain"], evidence={"storm": True})
{'rain': 1.0}
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

from doorlog.compilation.cache import CircuitCache
from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.errors import DoorlogError, NonGroundQuery
from doorlog.grounding.clausedb import ClauseDB
from doorlog.grounding.engine import Grounder
from doorlog.grounding.tables import GroundingLimits
from doorlog.inference import Observation, conditional_probabilities
from doorlog.loader import load_file, load_text
from doorlog.parser import parse_term
from doorlog.terms import Term, Term_, Var, is_ground

AtomLike = str | Term
"""An atom given by its text (parsed) or as a term."""
EVIDENCE_VALUES = {"true": True, "false": False}


class Program:
    """A parsed and loaded ProbLog program, ready to answer queries.

    ``text`` is the program's own source (None if it was built from a clause
    database); ``circuits`` keeps the circuits its batches and learning runs
    compile, for reuse by later ones of the same structure.
    """

    def __init__(self, db: ClauseDB, name: str = "<string>", text: str | None = None):
        self.db = db
        self.name = name
        self.text = text
        self.circuits = CircuitCache()

    @classmethod
    def from_string(cls, text: str, folder: str | Path | None = None,
                    name: str | None = None) -> Program:
        db = ClauseDB()
        load_text(db, text, name, Path(folder) if folder else None)
        return cls(db, name or "<string>", text)

    @classmethod
    def from_file(cls, path: str | Path) -> Program:
        db = ClauseDB()
        text = load_file(db, Path(path))
        return cls(db, str(path), text)

    def query(
        self,
        queries: Iterable[AtomLike] | None = None,
        evidence: Mapping[AtomLike, bool] | None = None,
        knowledge: str = "bdd",
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> dict[str, float]:
        """P(query | evidence) for every ground answer of every query.

        ``queries`` defaults to the program's ``query/1`` facts; ``evidence``
        adds to its ``evidence/1,2`` facts.  Keys are atoms as ProbLog prints them.
        ``portfolio`` says which variable orders to compile with (see
        :mod:`doorlog.compilation.portfolio`).
        """
        grounder = Grounder(self.db, limits)
        observed = self._program_evidence(grounder) + [
            (as_term(atom), bool(value)) for atom, value in (evidence or {}).items()]
        observations = [_observe(grounder, atom, value) for atom, value in observed]
        terms = self._program_queries(grounder) if queries is None else [
            as_term(q) for q in queries]
        answers = [_query_answers(grounder, term) for term in terms]
        grounder.program.check_groups()
        evidence_lits = [o.literal if o.value else -o.literal for o in observations if o.literal]
        open_queries = any(not is_ground(term) for term in terms)
        dropped = grounder.program.forced_false(evidence_lits) if (
            evidence_lits and open_queries) else set()
        literals: dict[str, int | None] = {}
        for term, found in zip(terms, answers, strict=True):
            literals.update(_open_query_filter(term, found, dropped))
        return conditional_probabilities(grounder.program, literals, observations, knowledge,
                                         portfolio)

    def _program_queries(self, grounder: Grounder) -> list[Term_]:
        if ("query", 1) not in self.db:
            return []
        return [answer.args[0] for answer, _ in grounder.solve(Term("query", (Var("Q"),)))]

    def _program_evidence(self, grounder: Grounder) -> list[tuple[Term_, bool]]:
        found = []
        if ("evidence", 1) in self.db:
            for answer, _ in grounder.solve(Term("evidence", (Var("E"),))):
                atom = answer.args[0]
                negated = type(atom) is Term and atom.functor in ("\\+", "not") \
                    and atom.arity == 1
                found.append((atom.args[0], False) if negated else (atom, True))
        if ("evidence", 2) in self.db:
            for answer, _ in grounder.solve(Term("evidence", (Var("E"), Var("V")))):
                atom, value = answer.args
                if str(value) not in EVIDENCE_VALUES:
                    raise DoorlogError(f"Evidence value must be true or false, not {value}",
                                       getattr(value, "location", None) or atom.location)
                found.append((atom, EVIDENCE_VALUES[str(value)]))
        return found


def as_term(atom: AtomLike) -> Term_:
    """The term of an atom given as text or as a term."""
    return parse_term(atom) if isinstance(atom, str) else atom


def _observe(grounder: Grounder, atom: Term_, value: bool) -> Observation:
    if not is_ground(atom):
        raise NonGroundQuery(f"Evidence atom {atom} is not ground",
                             getattr(atom, "location", None))
    return Observation(str(atom), grounder.literal(atom), value)


def _query_answers(grounder: Grounder, query: Term_) -> list[tuple[str, int]]:
    """(printed atom, literal) of every ground answer to a query."""
    if type(query) is Term:
        grounder.check_defined(query)
    found = []
    for answer, lit in grounder.solve(query):
        if lit and not is_ground(answer):
            raise NonGroundQuery(
                f"Query term still contains variables after grounding for query {answer}",
                getattr(query, "location", None))
        found.append((str(answer), lit))
    return found


def _open_query_filter(query: Term_, answers: list[tuple[str, int]], dropped: set[int]):
    """A ground query always gets an entry; an open one loses answers the evidence falsifies."""
    if is_ground(query):
        return {str(query): answers[0][1] if answers else None}
    kept = {name: lit for name, lit in answers if not (lit and lit in dropped)}
    return kept or {str(query): None}
