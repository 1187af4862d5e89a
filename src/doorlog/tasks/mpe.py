"""The most probable explanation: the likeliest world consistent with the evidence.

Over the probabilistic choices the queries and the evidence depend on (the
relevant ground program, as ``problog mpe`` grounds it), the world of
greatest probability in which the evidence holds: a max-product pass over
each part's circuit of the evidence, then the better branch at every node
on the way down (:meth:`doorlog.kc.circuit.Circuit.mpe`).  A part without
evidence needs no circuit: its choices are independent, so each takes its
likelier value (:class:`~doorlog.tasks.worlds.Forward`).  Independent
parts are maximised on their own; the probability is the product of theirs.

An annotated disjunction's head that no body, query or evidence uses is
part of its "none" (:meth:`~doorlog.tasks.worlds.Worlds.lumped_weights`).

Ties between equally probable worlds are broken by the circuit's structure,
so the same program always gives the same answer (towards true, as
``problog mpe`` answers ``0.5::x. query(x).``: without evidence for every
choice, on a BDD at the first variable in its order where worlds differ).  An annotated
disjunction's heads are one choice (the probability of a world counts each
ground AD once, as in marginal inference); ProbLog 2.3's MaxSAT-based
``mpe`` weighs them as independent facts, so for programs with ADs its
probability can differ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.errors import InconsistentEvidenceError
from doorlog.grounding.ground_program import GroundProgram
from doorlog.inference import Observation, inconsistency, split
from doorlog.tasks.worlds import Forward, PartCircuit, Worlds, format_log_probability


@dataclass
class Explanation:
    """A most probable world: its probability, its queries' values and its choices."""

    log_probability: float
    queries: dict[str, bool]
    """Each query's value in the world (in query order)."""
    choices: list[tuple[str, bool]] = field(default_factory=list)
    """Every relevant probabilistic fact or AD head, by label, with its value."""

    @property
    def probability(self) -> float:
        """The world's probability (0.0 if it underflows a float: see ``log_probability``)."""
        return math.exp(self.log_probability)

    def to_text(self) -> str:
        """As ``problog mpe`` prints it: one line per query (``\\+atom`` when false), or
        per choice when there are no queries, then ``% Probability: P``."""
        shown = list(self.queries.items()) if self.queries else self.choices
        lines = [name if value else f"\\+{name}" for name, value in shown]
        return "".join(f"{line}\n" for line in lines) + (
            f"% Probability: {format_log_probability(self.log_probability)}\n")

    def to_json(self) -> dict[str, object]:
        return {"probability": self.probability, "log_probability": self.log_probability,
                "queries": self.queries, "choices": [list(c) for c in self.choices]}


def most_probable_explanation(program: GroundProgram, queries: dict[str, int | None],
                              evidence: list[Observation], knowledge: str = "bdd",
                              portfolio: Portfolio = DEFAULT_PORTFOLIO) -> Explanation:
    """The most probable world of the relevant ground program given the evidence.

    Raises :class:`InconsistentEvidenceError` when no world has the evidence.
    """
    parts, settled = split(program, queries, evidence)
    values: dict[str, bool] = dict(settled)
    choices: list[tuple[str, bool]] = []
    log_probability = 0.0
    for part in parts:
        source: Worlds
        if part.evidence:
            compiled = PartCircuit.compile(program, part, knowledge, portfolio)
            weights, lumped = compiled.lumped_weights()
            log_best, world = compiled.circuit.mpe("evidence", weights)
            if log_best == -math.inf:
                raise InconsistentEvidenceError(inconsistency(evidence, part.evidence))
            source = compiled
        else:
            forward = Forward(program, part)
            weights, lumped = forward.lumped_weights()
            world = forward.most_probable(weights)
            log_best, source = forward.log_weight(world, weights), forward
        log_probability += log_best
        values.update(source.queries(world))
        choices += source.choices(world, lumped)
    return Explanation(log_probability, {name: values[name] for name in queries}, choices)
