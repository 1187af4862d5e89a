"""MAP: the most probable joint value of the query atoms given the evidence, the rest summed out.

Method: a branch-and-bound search over one circuit.  Each part is compiled
once with an indicator variable per query literal (``indicator <=>
literal``, as learning observes atoms: :mod:`doorlog.compilation.translate`).
Weighting an indicator (1, 0), (0, 1) or (1, 1) fixes the query false, true
or leaves it summed out, so one weighted count gives P(assigned queries,
evidence) with every other query summed out.  That count bounds every
completion of a partial assignment from above; the search assigns the
queries one by one (the likelier value first), and drops a branch whose
bound is no better than the best complete assignment found.  Exact; the
cost is one count per search node, 2 ** (k + 1) in the worst case for k
queries in a part, usually far fewer (the bound prunes), so it suits
tens of query atoms per independent part, not hundreds.

Ties go to the assignment found first (queries true before false when
their bounds tie).  Independent parts are searched on their own: the
joint maximum is the product of theirs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.errors import InconsistentEvidenceError
from doorlog.grounding.ground_program import GroundProgram
from doorlog.inference import Observation, inconsistency, split
from doorlog.kc.circuit import Circuit


@dataclass
class Assignment:
    """The MAP value of each query and its probability given the evidence."""

    queries: dict[str, bool]
    probability: float
    """P(queries = these values | evidence)."""

    def to_text(self) -> str:
        """One ``atom:\\t1`` / ``atom:\\t0`` line per query (as ``problog map``), then
        ``% Probability: P`` (ProbLog prints a SCORE of its own instead)."""
        lines = "".join(f"{name}:\t{int(value)}\n" for name, value in self.queries.items())
        return lines + f"% Probability: {self.probability:.10g}\n"


def most_probable_assignment(program: GroundProgram, queries: dict[str, int | None],
                             evidence: list[Observation], knowledge: str = "bdd",
                             portfolio: Portfolio = DEFAULT_PORTFOLIO) -> Assignment:
    """The MAP assignment of the queries given the evidence (see the module docstring)."""
    parts, settled = split(program, queries, evidence)
    values: dict[str, bool] = dict(settled)
    log_probability = 0.0
    for part in parts:
        literals = list(dict.fromkeys(part.queries.values()))
        circuit = portfolio.compile(program, part.nodes, {"evidence": part.evidence},
                                    knowledge, observed=literals)
        best, log_p = _search(circuit, literals)
        if best is None:
            raise InconsistentEvidenceError(inconsistency(evidence, part.evidence))
        values.update((name, best[lit]) for name, lit in part.queries.items())
        log_probability += log_p
    return Assignment({name: values[name] for name in queries}, math.exp(log_probability))


def _search(circuit: Circuit, literals: list[int]) -> tuple[dict[int, bool] | None, float]:
    """Branch and bound over the query literals' indicators: (best values, ln P(values | e))."""
    indicator = {lit: var for var, lit in circuit.formula.indicators}
    weights = list(circuit.formula.weights)
    z = circuit.wmc("evidence", weights)
    if z <= 0.0:
        return None, -math.inf
    best: tuple[dict[int, bool] | None, float] = (None, 0.0)  # values, count

    def count() -> float:
        return circuit.wmc("evidence", weights)

    def visit(depth: int, assigned: dict[int, bool], bound: float) -> None:
        nonlocal best
        if bound <= best[1]:
            return
        if depth == len(literals):
            best = dict(assigned), bound
            return
        var = indicator[literals[depth]]
        branches = []
        for value in (True, False):
            weights[var] = (0.0, 1.0) if value else (1.0, 0.0)
            branches.append((count(), value))
        branches.sort(key=lambda b: -b[0])  # stable: true first on a tie
        for branch_bound, value in branches:
            weights[var] = (0.0, 1.0) if value else (1.0, 0.0)
            assigned[literals[depth]] = value
            visit(depth + 1, assigned, branch_bound)
            del assigned[literals[depth]]
        weights[var] = (1.0, 1.0)

    visit(0, {}, z)
    values, best_count = best
    if values is None:  # every count underflowed: the evidence is far below a float
        raise InconsistentEvidenceError("MAP needs an evidence probability above 1e-308")
    return values, math.log(best_count) - math.log(z)
