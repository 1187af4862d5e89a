"""Analysis of a formula's atom definitions that every compiler needs.

The definitions (atom -> bodies, a body a tuple of literals, negative for
negation) may be cyclic; only positive cycles have a meaning (the least model),
so both compilers split the atoms into strongly connected sets, solve the
cyclic ones, and need the same facts about them: which sets are cyclic, that
no cycle goes through a negation, and which atoms of a set are used outside it
(only those need final functions).

>>> definitions = {10: [(1,), (11,)], 11: [(10, 2)], 12: [(-10,)]}
>>> strongly_connected_atoms(definitions)
[[11, 10], [12]]
>>> [is_cyclic(definitions, unit) for unit in ([11, 10], [12])]
[True, False]
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping, Sequence

from doorlog.errors import NegativeCycle
from doorlog.kc.formula import Body, Formula

Definitions = Mapping[int, Sequence[Body]]


def strongly_connected_atoms(definitions: Definitions) -> list[list[int]]:
    """Tarjan's SCCs of the atom dependency graph, dependencies first (iterative)."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    result: list[list[int]] = []

    def successors(atom: int) -> list[int]:
        return list(dict.fromkeys(
            abs(lit) for body in definitions[atom] for lit in body if abs(lit) in definitions))

    for start in definitions:
        if start in index:
            continue
        work = [(start, iter(successors(start)))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            atom, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(successors(child))))
                    break
                if child in on_stack:
                    low[atom] = min(low[atom], index[child])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[atom])
                if low[atom] == index[atom]:
                    scc = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        scc.append(member)
                        if member == atom:
                            break
                    result.append(scc)
    return result


def is_cyclic(definitions: Definitions, unit: Sequence[int]) -> bool:
    """Whether ``unit`` (a list of atoms) needs solving: several atoms, or one on itself."""
    return len(unit) > 1 or any(abs(lit) == unit[0] for body in definitions[unit[0]]
                                for lit in body)


def cyclic_atoms(definitions: Definitions) -> set[int]:
    """The atoms on a cycle of ``definitions``."""
    return {atom for unit in strongly_connected_atoms(definitions)
            if is_cyclic(definitions, unit) for atom in unit}


def check_positive(definitions: Definitions, unit: Collection[int]) -> None:
    """Raise ``NegativeCycle`` if an atom of ``unit`` uses the negation of one.

    The grounder rejects negative cycles it sees; this is the compilers' own
    guarantee, since a formula can be written by hand.
    """
    members = set(unit)
    for atom in unit:
        for body in definitions[atom]:
            if any(lit < 0 and -lit in members for lit in body):
                raise NegativeCycle(f"Negative cycle detected among {len(unit)} ground atoms")


def used_outside(formula: Formula, units: Sequence[Sequence[int]],
                 atoms: Iterable[int] | None = None) -> set[int]:
    """Atoms used by the roots, the indicators, or (in their bodies) ``atoms`` of another unit.

    ``atoms`` defaults to every defined atom; a compiler that builds only
    some atoms passes those.
    """
    unit_of = {atom: i for i, unit in enumerate(units) for atom in unit}
    used = {abs(lit) for lits in formula.roots.values() for lit in lits}
    used.update(abs(lit) for _, lit in formula.indicators)
    for atom in formula.definitions if atoms is None else atoms:
        used.update(abs(lit) for body in formula.definitions[atom] for lit in body
                    if unit_of.get(abs(lit), unit_of[atom]) != unit_of[atom])
    return used


def needed_atoms(formula: Formula) -> set[int]:
    """Atoms the roots and indicators depend on."""
    definitions = formula.definitions
    stack = [abs(lit) for lits in formula.roots.values() for lit in lits]
    stack += [abs(lit) for _, lit in formula.indicators]
    seen: set[int] = set()
    while stack:
        node = stack.pop()
        if node not in seen and node in definitions:
            seen.add(node)
            stack.extend(abs(lit) for body in definitions[node] for lit in body)
    return seen


def wrapped_node(bodies: Mapping[int, Collection[Body]], node: int) -> int:
    """The node an atom merely renames (one body of one literal), transitively.

    ``bodies`` has the atoms' bodies (choices have none): a formula's
    definitions or a ground program's bodies.

    >>> wrapped_node({5: [(6,)], 6: [(2,)]}, 5), wrapped_node({5: [(6, 7)]}, 5)
    (2, 5)
    """
    seen = {node}
    while node in bodies and len(bodies[node]) == 1:
        (body,) = bodies[node]
        if len(body) != 1 or abs(body[0]) in seen:
            break
        node = abs(body[0])
        seen.add(node)
    return node
