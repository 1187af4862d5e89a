"""``Program``: the Python entry point, from program text to probabilities.

>>> p = Program.from_string("0.3::rain. 0.6::wind. storm :- rain, wind. query(storm).")
>>> round(p.query()["storm"], 6)
0.18
>>> p.query(["rain"], evidence={"storm": True})
{'rain': 1.0}
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

from doorlog.compilation.cache import CircuitCache
from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.errors import (
    CallModeError,
    DoorlogError,
    InvalidArgumentType,
    NonGroundQuery,
    UsageError,
)
from doorlog.grounding.arithmetic import evaluate
from doorlog.grounding.clausedb import ClauseDB, is_decision
from doorlog.grounding.engine import Grounder, Subquery
from doorlog.grounding.ground_program import CERTAIN, GroundProgram
from doorlog.grounding.tables import GroundingLimits
from doorlog.grounding.unify import numbered
from doorlog.inference import Observation, conditional_probabilities
from doorlog.kc.circuit import compilers
from doorlog.loader import load_file, load_text
from doorlog.parser import parse_term
from doorlog.tasks.dt import Strategy, best_strategy
from doorlog.tasks.explain import Explanations, explain
from doorlog.tasks.ground import Ground
from doorlog.tasks.map_inference import Assignment, most_probable_assignment
from doorlog.tasks.mpe import Explanation, most_probable_explanation
from doorlog.tasks.sample import Sample, draw_samples
from doorlog.terms import Term, Term_, Var, is_ground

AtomLike = str | Term
"""An atom given by its text (parsed) or as a term."""
EvidenceLike = Mapping[AtomLike, bool] | Iterable[tuple[AtomLike, bool]] | None
"""Evidence given to the Python API: a mapping of atoms to values, or (atom, value) pairs."""
EVIDENCE_VALUES = MappingProxyType({"true": True, "false": False})
"""Evidence values as ProbLog writes them; the Python API also takes ``bool``."""


class Program:
    """A parsed and loaded ProbLog program, ready to answer queries.

    ``text`` is the program's own source (None if it was built from a clause
    database); ``circuits`` keeps the circuits its batches and learning runs
    compile, for reuse by later ones of the same structure.
    """

    def __init__(self, db: ClauseDB, name: str = "<string>", text: str | None = None):
        if not isinstance(db, ClauseDB):
            raise UsageError(f"Program() takes a ClauseDB, not {type(db).__name__}: "
                             f"use Program.from_string(text) or Program.from_file(path)")
        self.db = db
        self.name = name
        self.text = text
        self.circuits = CircuitCache()

    @classmethod
    def from_string(cls, text: str, folder: str | Path | None = None,
                    name: str | None = None, arguments: Sequence[str] = ()) -> Program:
        """The program in ``text``; ``arguments`` are what ``cmd_args/1`` gives."""
        db = ClauseDB(arguments)
        load_text(db, text, name, Path(folder) if folder else None)
        return cls(db, name or "<string>", text)

    @classmethod
    def from_sources(cls, sources: Sequence[str | Path | tuple[str, str]],
                     arguments: Sequence[str] = ()) -> Program:
        """Several files (or ``(text, name)`` pairs) read in order as one program."""
        db = ClauseDB(arguments)
        for source in sources:
            if isinstance(source, tuple):
                load_text(db, source[0], source[1], None)
            else:
                load_file(db, Path(source), main=False)
        return cls(db, " + ".join(s[1] if isinstance(s, tuple) else str(s) for s in sources))

    @classmethod
    def from_file(cls, path: str | Path, arguments: Sequence[str] = ()) -> Program:
        db = ClauseDB(arguments)
        text = load_file(db, Path(path))
        return cls(db, str(path), text)

    def query(
        self,
        queries: AtomLike | Iterable[AtomLike] | None = None,
        evidence: EvidenceLike = None,
        knowledge: str = "bdd",
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> dict[str, float]:
        """P(query | evidence) for every ground answer of every query.

        ``queries`` (one query, or several; a string is one query) defaults to
        the program's ``query/1`` facts; ``evidence`` (a mapping or (atom,
        value) pairs; values ``True``/``False`` or ``"true"``/``"false"``) adds
        to its ``evidence/1,2`` facts.  Keys are atoms as ProbLog prints them.
        ``portfolio`` says which variable orders to compile with (see
        :mod:`doorlog.compilation.portfolio`).
        """
        program, literals, observations = self._grounded(queries, evidence, knowledge, limits,
                                                         propagate=True)
        return conditional_probabilities(program, literals, observations, knowledge, portfolio)

    def mpe(
        self,
        evidence: EvidenceLike = None,
        queries: AtomLike | Iterable[AtomLike] | None = None,
        knowledge: str = "bdd",
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> Explanation:
        """The most probable world given the evidence (see :mod:`doorlog.tasks.mpe`).

        Queries and evidence are given and defaulted as for :meth:`query`;
        the world ranges over the choices they depend on.

        >>> p = Program.from_string("0.3::rain. 0.6::wind. wet :- rain. query(wind).")
        >>> print(p.mpe(evidence={"wet": True}).to_text(), end="")
        wind
        % Probability: 0.18
        """
        program, literals, observations = self._grounded(queries, evidence, knowledge, limits)
        return most_probable_explanation(program, literals, observations, knowledge, portfolio)

    def map(
        self,
        queries: AtomLike | Iterable[AtomLike] | None = None,
        evidence: EvidenceLike = None,
        knowledge: str = "bdd",
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> Assignment:
        """The most probable joint value of the queries given the evidence, everything
        else summed out (see :mod:`doorlog.tasks.map_inference`).

        >>> p = Program.from_string("0.3::x. 0.6::y. z :- x. z :- y. evidence(z).")
        >>> p.map(["x", "y"]).queries
        {'x': False, 'y': True}
        """
        program, literals, observations = self._grounded(queries, evidence, knowledge, limits)
        return most_probable_assignment(program, literals, observations, knowledge, portfolio)

    def decide(
        self,
        evidence: EvidenceLike = None,
        knowledge: str = "bdd",
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> Strategy:
        """The ``?::d`` decisions that maximise the expected ``utility/2`` given the
        evidence (see :mod:`doorlog.tasks.dt`).

        >>> p = Program.from_string("0.3::rain. ?::umbrella. wet :- rain, \\\\+umbrella. "
        ...                         "utility(wet, -10). utility(umbrella, -2).")
        >>> p.decide().decisions, p.decide().utility
        ({'umbrella': True}, -2.0)
        """
        grounder, observations = self._observed(evidence, knowledge, limits, decisions=True)
        decisions: dict[str, int | None] = {}
        for clause in self.db.clauses:
            if is_decision(clause.probability):
                decisions.update(_query_answers(grounder, clause.head))
        utilities = []
        if ("utility", 2) in self.db:
            for answer, _ in grounder.solve(Term("utility", (Var("A"), Var("U")))):
                atom, positive = _evidence_atom(answer.args[0])
                utilities.append((str(answer.args[0]),
                                  _signed(grounder.literal(atom), positive),
                                  float(evaluate(answer.args[1], atom.location))))
        grounder.program.check_groups()
        return best_strategy(grounder.program, decisions, utilities, observations, knowledge,
                             portfolio)

    def sample(
        self,
        n: int,
        seed: int | None = None,
        evidence: EvidenceLike = None,
        queries: AtomLike | Iterable[AtomLike] | None = None,
        knowledge: str = "bdd",
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> list[Sample]:
        """``n`` exact samples of the queries given the evidence (see
        :mod:`doorlog.tasks.sample`); the same ``seed`` gives the same samples."""
        program, literals, observations = self._grounded(queries, evidence, knowledge, limits)
        return draw_samples(program, literals, observations, n, seed, knowledge, portfolio)

    def explain(
        self,
        queries: AtomLike | Iterable[AtomLike] | None = None,
        evidence: EvidenceLike = None,
        limit: int | None = None,
        limits: GroundingLimits | None = None,
        portfolio: Portfolio = DEFAULT_PORTFOLIO,
    ) -> Explanations:
        """Each query's disjoint proofs, most probable first (at most ``limit``), and its
        probability given the evidence (see :mod:`doorlog.tasks.explain`).

        >>> p = Program.from_string("0.3::x. 0.6::y. z :- x. z :- y. query(z).")
        >>> for proof in p.explain().proofs["z"]:
        ...     print(proof)
        z :- y.  % P=0.6
        z :- x, \\+y.  % P=0.12
        """
        program, literals, observations = self._grounded(queries, evidence, "bdd", limits)
        return explain(program, literals, observations, limit, portfolio)

    def ground(
        self,
        queries: AtomLike | Iterable[AtomLike] | None = None,
        evidence: EvidenceLike = None,
        limits: GroundingLimits | None = None,
    ) -> Ground:
        """The relevant ground program of the queries and evidence (see
        :mod:`doorlog.tasks.ground`: ``to_pl``, ``to_dot``, ``to_cnf``, ``to_json``,
        ``to_networkx``).

        >>> print(Program.from_string("0.3::a. 0.4::b :- a. query(b).").ground().to_pl(), end="")
        0.3::a.
        0.4::b :- a.
        query(b).
        """
        return Ground.of(*self._grounded(queries, evidence, "bdd", limits))

    def _grounded(self, queries: object, evidence: object, knowledge: str,
                  limits: GroundingLimits | None, propagate: bool = False
                  ) -> tuple[GroundProgram, dict[str, int | None], list[Observation]]:
        """The ground program of the queries and evidence, the queries' literals by
        name (None: no proof) and the observations.

        With ``propagate`` the queries are grounded under what the evidence
        forces, as ProbLog's marginal task does by default: a body fails at a
        goal the evidence falsifies, so goals after it (which may never end)
        are not grounded.  The other tasks ground as ProbLog's do, without it.
        """
        grounder, observations = self._observed(evidence, knowledge, limits)
        evidence_lits = [o.literal if o.value else -o.literal for o in observations if o.literal]
        if propagate and evidence_lits:
            grounder.assume(*grounder.program.forced(evidence_lits))
        terms = self._program_queries(grounder) if queries is None else [
            as_atom(q) for q in _listed(queries)]
        answers = [_query_answers(grounder, term) for term in terms]
        grounder.program.check_groups()
        open_queries = any(not is_ground(term) for term in terms)
        dropped = grounder.program.forced(evidence_lits)[0] if (
            evidence_lits and open_queries) else set()
        literals: dict[str, int | None] = {}
        for term, found in zip(terms, answers, strict=True):
            literals.update(_open_query_filter(term, found, dropped))
        return grounder.program, literals, observations

    def _observed(self, evidence: object, knowledge: str, limits: GroundingLimits | None,
                  decisions: bool = False) -> tuple[Grounder, list[Observation]]:
        """A grounder for a task, and the program's and the caller's evidence in it."""
        if knowledge not in compilers():
            raise UsageError(f"Unknown knowledge compiler {knowledge!r}; choose from "
                             f"{', '.join(compilers())}")
        grounder = Grounder(self.db, limits, subquery=self._subquery(limits, knowledge),
                            decisions=decisions)
        observed = self._program_evidence(grounder) + [
            (as_atom(atom), evidence_value(value)) for atom, value in _pairs(evidence)]
        return grounder, [_observe(grounder, atom, value) for atom, value in observed]

    def _subquery(self, limits: GroundingLimits | None, knowledge: str) -> Subquery:
        """subquery/2,3 for this program: each answer of a goal with P(answer | evidence),
        from a grounding of its own (and so a circuit of its own)."""

        def subquery(goal: Term, evidence: list[Term_]) -> list[tuple[Term_, float]]:
            grounder = Grounder(self.db, limits, subquery=subquery)
            observations = [_observe(grounder, *_evidence_atom(atom)) for atom in evidence]
            answers = grounder.solve(goal)
            names = {answer_name(term): (term, lit) for term, lit in answers}
            for term, lit in answers:
                if lit and not is_ground(term):
                    raise NonGroundQuery(f"subquery of a goal that stays non-ground: {term}",
                                         goal.location)
            probabilities = conditional_probabilities(
                grounder.program, {n: lit for n, (_, lit) in names.items()}, observations,
                knowledge)
            return [(term, probabilities[name]) for name, (term, _) in names.items()]

        return subquery

    def _program_queries(self, grounder: Grounder) -> list[Term_]:
        if ("query", 1) not in self.db:
            return []
        queries = [answer.args[0] for answer, _ in grounder.solve(Term("query", (Var("Q"),)))]
        for query in queries:
            if type(query) is Var:
                raise CallModeError("A query must be a callable term, not a variable",
                                    self._clause_location("query", query))
            if type(query) is not Term:
                raise InvalidArgumentType(f"A query must be a callable term, not {query}",
                                          self._clause_location("query", query))
        return queries

    def _clause_location(self, name: str, *args: Term_):
        """Where the first clause for ``name(args)`` is written (for messages), by
        its first argument."""
        for clause in self.db.matching(Term(name, args)):
            if clause.head.args[0] == args[0] or type(clause.head.args[0]) is Var:
                return clause.location
        return None

    def _program_evidence(self, grounder: Grounder) -> list[tuple[Term_, bool]]:
        found = []
        if ("evidence", 1) in self.db:
            for answer, _ in grounder.solve(Term("evidence", (Var("E"),))):
                found.append(_evidence_atom(answer.args[0]))
        if ("evidence", 2) in self.db:
            for answer, _ in grounder.solve(Term("evidence", (Var("E"), Var("V")))):
                atom, value = answer.args
                if str(value) not in EVIDENCE_VALUES:
                    raise DoorlogError(f"Evidence value must be true or false, not {value}",
                                       getattr(value, "location", None)
                                       or getattr(atom, "location", None)  # a number has none
                                       or self._clause_location("evidence", atom, Var("_")))
                found.append((atom, EVIDENCE_VALUES[str(value)]))
        return found


def as_atom(query: object) -> Term:
    """A query or evidence atom given to the Python API: a string or a term."""
    term = parse_term(query) if isinstance(query, str) else query
    if type(term) is not Term:
        raise UsageError(f"A query or evidence atom must be a string or a callable "
                         f"term, not {query!r}")
    return term


def evidence_value(value: object) -> bool:
    """``True``/``False`` (numpy's too), or ProbLog's ``true``/``false`` as strings."""
    if isinstance(value, bool) or getattr(getattr(value, "dtype", None), "kind", "") == "b":
        return bool(value)
    if isinstance(value, str) and value in EVIDENCE_VALUES:
        return EVIDENCE_VALUES[value]
    raise UsageError(f"An evidence value must be True or False (or 'true'/'false'), "
                     f"not {value!r}")


def _listed(queries: object) -> list[object]:
    """One query (a string or a term) or an iterable of them."""
    if isinstance(queries, str | Term):
        return [queries]
    if not isinstance(queries, Iterable):
        raise UsageError(f"Queries must be a string, a term or a list of them, "
                         f"not {queries!r}")
    return list(queries)


def _pairs(evidence: object) -> list[tuple[object, object]]:
    """Evidence given as a mapping or as (atom, value) pairs."""
    if evidence is None:
        return []
    if isinstance(evidence, Mapping):
        return list(evidence.items())
    if isinstance(evidence, Iterable) and not isinstance(evidence, str):
        pairs = list(evidence)
        if all(isinstance(p, tuple | list) and len(p) == 2 for p in pairs):
            return [tuple(p) for p in pairs]
    raise UsageError(f"Evidence must be a mapping of atoms to True/False or a list of "
                     f"(atom, value) pairs, not {evidence!r}")


def _evidence_atom(atom: Term_) -> tuple[Term_, bool]:
    """An evidence atom as ProbLog writes it, ``\\+ a`` (or ``not a``) for a false one."""
    if type(atom) is Term and atom.functor in ("\\+", "not") and atom.arity == 1:
        return atom.args[0], False
    return atom, True


def _signed(lit: int | None, positive: bool) -> int | None:
    """The literal of an atom or of its negation (None: never true; ``CERTAIN``: always)."""
    if positive:
        return lit
    return CERTAIN if lit is None else None if lit == CERTAIN else -lit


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
        found.append((answer_name(answer), lit))
    return found


def _open_query_filter(query: Term_, answers: list[tuple[str, int]], dropped: set[int]):
    """A ground query always gets an entry; an open one loses answers the evidence
    falsifies (as ProbLog's evidence propagation drops them), unless that would
    leave none: then they are listed, with probability 0, rather than the query."""
    if is_ground(query):
        return {str(query): answers[0][1] if answers else None}
    kept = {name: lit for name, lit in answers if not (lit and lit in dropped)}
    return kept or dict(answers) or {answer_name(query): None}


def answer_name(answer: Term_) -> str:
    """An answer as printed: its variables (if any) named X1, X2, ... in order."""
    return str(answer if is_ground(answer) else numbered((answer,))[0])
