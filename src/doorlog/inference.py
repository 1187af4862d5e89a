"""Conditional probabilities of query literals from a ground program.

P(q | e) = WMC(q ∧ e) / WMC(e).  The relevant ground program is first split
into independent parts (no shared node or choice group): evidence in one part
cannot change a query in another, so each part is compiled on its own with
only its own evidence.  Many independent instances then cost linear time
instead of one exponential circuit.
"""

from __future__ import annotations

from typing import NamedTuple

from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Portfolio
from doorlog.errors import InconsistentEvidenceError
from doorlog.grounding.ground_program import CERTAIN, GroundProgram


class Observation(NamedTuple):
    """An evidence atom: its literal (None if it has no proof at all) and value."""

    name: str
    literal: int | None
    value: bool


def conditional_probabilities(
    program: GroundProgram,
    queries: dict[str, int | None],
    evidence: list[Observation],
    knowledge: str = "bdd",
    portfolio: Portfolio = DEFAULT_PORTFOLIO,
) -> dict[str, float]:
    """P(query | evidence) for each named query literal (None: no proof, so 0).

    Each part's circuit is compiled with ``portfolio``'s plain attempts: it
    is evaluated once, for its own evidence and queries only.
    """
    evidence_lits = _evidence_literals(evidence)
    roots = [abs(lit) for lit in list(queries.values()) + evidence_lits if lit]
    nodes = program.relevant_nodes(roots)
    parts = _independent_parts(program, nodes)
    part_of = {node: i for i, part in enumerate(parts) for node in part}
    part_evidence: dict[int, list[int]] = {}
    for lit in evidence_lits:
        part_evidence.setdefault(part_of[abs(lit)], []).append(lit)
    part_queries: dict[int, dict[str, int]] = {}
    results: dict[str, float] = {}
    for name, lit in queries.items():
        if lit is None or lit == CERTAIN:
            results[name] = 0.0 if lit is None else 1.0
        else:
            part_queries.setdefault(part_of[abs(lit)], {})[name] = lit
    for part in set(part_evidence) | set(part_queries):
        ev = tuple(part_evidence.get(part, ()))
        named = part_queries.get(part, {})
        roots_by_name = {"evidence": ev} | {f"q:{n}": (lit, *ev) for n, lit in named.items()}
        circuit = portfolio.compile(program, parts[part], roots_by_name, knowledge)
        z = circuit.wmc("evidence")
        if z <= 0.0:
            raise InconsistentEvidenceError(_inconsistency(evidence, ev))
        for name in named:
            results[name] = min(1.0, max(0.0, circuit.wmc(f"q:{name}") / z))
    return {name: results[name] for name in queries}


def _evidence_literals(evidence: list[Observation]) -> list[int]:
    """Literals of the uncertain evidence; certain contradictions raise at once."""
    literals = []
    for obs in evidence:
        holds_always = obs.literal == CERTAIN
        never = obs.literal is None
        if (never and obs.value) or (holds_always and not obs.value):
            raise InconsistentEvidenceError(
                f"Inconsistent evidence detected: '{obs.name}' is "
                f"{'never' if never else 'always'} true but observed "
                f"{'true' if obs.value else 'false'}")
        if not (never or holds_always):
            literals.append(obs.literal if obs.value else -obs.literal)
    return literals


def _inconsistency(evidence: list[Observation], lits: tuple[int, ...]) -> str:
    names = [o.name for o in evidence if o.literal and
             (o.literal if o.value else -o.literal) in lits]
    return ("Inconsistent evidence detected: the evidence "
            + ", ".join(f"'{n}'" for n in names) + " has probability 0")


def _independent_parts(program: GroundProgram, nodes: list[int]) -> list[list[int]]:
    """Connected components of the relevant nodes, each in discovery order."""
    parent = {node: node for node in nodes}

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for node in nodes:
        root = find(node)
        for child in program.children(node):
            other = find(child)
            if other != root:
                parent[other] = root
    parts: dict[int, list[int]] = {}
    for node in nodes:
        parts.setdefault(find(node), []).append(node)
    return list(parts.values())
