"""The order in which the BDD compiler builds atoms: strongly connected sets, grown.

An acyclic atom is built from its bodies once the atoms it uses are built; a
cyclic set is solved as one system of equations (:mod:`.fixpoint`).  Only
the atoms that later units or the roots use need final functions, which the
elimination has to substitute back, so a system is worth growing by the
acyclic atoms above it that depend on it alone.
"""

from __future__ import annotations

from doorlog.kc.analysis import Definitions, is_cyclic, strongly_connected_atoms


def compilation_units(definitions: Definitions) -> list[list[int]]:
    """The strongly connected atom sets in dependency order, cyclic ones grown upwards.

    An acyclic atom that depends, positively and through other such atoms,
    on one cyclic set alone joins that set's system of equations instead of
    being built from its final functions (the disjunctions of those finals
    are what it would cost).  A set that a unit it does not absorb depends
    on is closed: it is compiled before that unit, so it takes no later atom.
    Invariant: every unit comes after the units its atoms use.
    """
    sccs = strongly_connected_atoms(definitions)
    placed: list[tuple[int, list[int]]] = []  # (position in ``sccs``, unit)
    system_of: dict[int, int] = {}  # a system's atom -> its index in ``systems``
    systems: list[list[int]] = []
    last: list[int] = []  # position of each system's latest atom
    closed: set[int] = set()
    reaches: dict[int, frozenset[int]] = {}  # an atom outside systems -> systems below it
    for position, scc in enumerate(sccs):
        below: set[int] = set()
        negated = False
        for atom in scc:
            for body in definitions[atom]:
                for lit in body:
                    dep = abs(lit)
                    if dep in scc or dep not in definitions:
                        continue
                    found = {system_of[dep]} if dep in system_of else reaches[dep]
                    below |= found
                    negated |= lit < 0 and bool(found)
        cyclic = is_cyclic(definitions, scc)
        if not cyclic and len(below) == 1 and not negated and not below & closed:
            index = below.pop()
            systems[index].append(scc[0])
            system_of[scc[0]] = index
            last[index] = position
            continue
        closed |= below
        if cyclic:
            system_of.update((atom, len(systems)) for atom in scc)
            systems.append(list(scc))
            last.append(position)
        else:
            reaches[scc[0]] = frozenset(below)
            placed.append((position, scc))
    placed += [(last[i], system) for i, system in enumerate(systems)]
    placed.sort(key=lambda item: item[0])
    return [unit for _, unit in placed]
