"""Explanations: each query as disjoint proofs, most probable first, as ``problog explain``.

A query's BDD (conjoined with the evidence, if any) is a disjoint sum of
products: each path to true fixes some choices and leaves the others free,
and the paths are mutually exclusive, so their probabilities add up to the
query's.  :meth:`doorlog.kc.circuit.Circuit.terms` pops them heaviest
first (a best-first search over the BDD), so the first proofs come without
enumerating the rest.  A proof is printed ``query :- c1, \\+c2, ...  % P=p``
over the probabilistic facts and AD heads it fixes; for an annotated
disjunction, the head chosen stands for the group (its other heads are then
false), and "none of the heads" is written as every head negated.  With
evidence, ``p`` is P(proof | evidence), so a query's proofs add up to
P(query | evidence); ProbLog 2.3's ``explain`` ignores evidence.  The
instances of one probabilistic rule share its head as their label; in a
proof they are numbered (``'$choice'(h)#1``, in grounding order), where
ProbLog prints its internal ``choice(Node, Index, Head, Substitution...)``.

Cyclic programs: a proof is a set of choices under which the query is true
in the least model; the derivations around the cycle are not listed.  As
in ProbLog, the proofs are disjoint terms of the compiled function, not the
minimal proofs of the SLD tree (those overlap, and their probabilities do
not add up).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from itertools import islice

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.compilation.translate import ChoiceVariable, NoneVariable
from doorlog.errors import InconsistentEvidenceError
from doorlog.grounding.ground_program import GroundProgram
from doorlog.inference import Observation, inconsistency, split
from doorlog.kc.formula import Formula
from doorlog.kc.semiring import LogProbability
from doorlog.tasks.worlds import PartCircuit

Literal = tuple[str, bool]


@dataclass
class Proof:
    """One disjoint term of a query: choices (label, value) and its probability."""

    query: str
    literals: list[Literal]
    probability: float

    def __str__(self) -> str:
        body = ", ".join(name if value else f"\\+{name}" for name, value in self.literals)
        return f"{self.query} :- {body or 'true'}.  % P={self.probability:.8g}"


@dataclass
class Explanations:
    """The proofs of every query (in query order) and its probability given the evidence."""

    proofs: dict[str, list[Proof]]
    probabilities: dict[str, float]

    def proofs_text(self) -> str:
        """The ``Proofs`` section of ``problog explain`` (a blank line after each query)."""
        blocks = "".join("".join(f"{proof}\n" for proof in proofs) + "\n"
                         for proofs in self.proofs.values())
        return f"Proofs\n------\n{blocks}\n"

    def to_json(self) -> dict[str, object]:
        return {name: {"probability": self.probabilities[name],
                       "proofs": [{"literals": [list(lit) for lit in proof.literals],
                                   "probability": proof.probability} for proof in proofs]}
                for name, proofs in self.proofs.items()}


def explain(program: GroundProgram, queries: dict[str, int | None],
            evidence: list[Observation], limit: int | None = None,
            portfolio: Portfolio = DEFAULT_PORTFOLIO) -> Explanations:
    """The proofs of each query (at most ``limit`` each), most probable first.

    A query without a proof has none; a certain one has the empty proof.
    """
    parts, settled = split(program, queries, evidence)
    proofs: dict[str, list[Proof]] = {
        name: [Proof(name, [], 1.0)] if value else [] for name, value in settled.items()}
    probabilities = {name: float(value) for name, value in settled.items()}
    for part in parts:
        circuit = PartCircuit.compile(program, part, "bdd", portfolio, query_roots=True).circuit
        logs = circuit.evaluate(LogProbability())
        if logs["evidence"] == -math.inf:
            raise InconsistentEvidenceError(inconsistency(evidence, part.evidence))
        names = choice_names(circuit.formula)
        for name in part.queries:
            probabilities[name] = min(1.0, math.exp(logs[f"q:{name}"] - logs["evidence"]))
            terms = islice(circuit.terms(f"q:{name}"), limit)
            proofs[name] = [Proof(name, readable(circuit.formula, tested, names),
                                  math.exp(log_mass - logs["evidence"]))
                            for log_mass, tested in terms]
    return Explanations({name: proofs[name] for name in queries},
                        {name: probabilities[name] for name in queries})


def choice_names(formula: Formula) -> dict[ChoiceVariable, str]:
    """Each choice's label, numbered ``#1``, ``#2``, ... in node order where several
    choices share it (the instances of ``p::h :- b(X).``, one per ``X``, are all
    labelled by ``h``): a proof must never read ``h, \\+h``."""
    choices = sorted(label for label in formula.labels if type(label) is ChoiceVariable)
    shared = Counter(str(label) for label in choices)
    seen: Counter[str] = Counter()
    names = {}
    for label in choices:
        name = str(label)
        if shared[name] > 1:
            seen[name] += 1
            name = f"{name}#{seen[name]}"
        names[label] = name
    return names


def readable(formula: Formula, tested: list[tuple[int, bool]],
             names: dict[ChoiceVariable, str]) -> list[Literal]:
    """A term's variables as choices (named by ``names``), in the ground program's order:
    an AD's chosen head alone, its "none" as every head negated."""
    group_of = {var: i for i, group in enumerate(formula.groups) for var in group}
    chosen = {group_of[var] for var, value in tested if value and var in group_of}
    literals: dict[ChoiceVariable, bool] = {}
    for var, value in tested:
        label, group = formula.labels[var], group_of.get(var)
        if type(label) is NoneVariable and value and group is not None:
            heads = (formula.labels[member] for member in formula.groups[group])
            literals.update((head, False) for head in heads if isinstance(head, ChoiceVariable))
        elif type(label) is ChoiceVariable and (value or group not in chosen):
            literals[label] = value
    return [(names[label], value) for label, value in sorted(literals.items())]
