"""The elimination of :mod:`doorlog.kc.fixpoint` against Kleene iteration, world by world.

Random monotone systems ``x = OR of (choices AND atoms)``, with self loops,
mutual recursion and atom variables placed anywhere among the choices: for
every assignment of the choices, the least solution of each needed atom is
the limit of iterating the equations from all atoms false.
"""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from doorlog.kc.bdd import BDD
from doorlog.kc.fixpoint import least_solution

Body = tuple[frozenset[int], frozenset[int]]
"""The choices and the atoms a body's conjunction tests."""

CHOICES = 4


@st.composite
def systems(draw: st.DrawFn) -> tuple[list[list[Body]], list[int], set[int]]:
    """(each atom's bodies, the position of each atom's variable among the choices, needed)."""
    atoms = draw(st.integers(1, 6))
    body = st.tuples(st.frozensets(st.integers(0, CHOICES - 1), max_size=2),
                     st.frozensets(st.integers(0, atoms - 1), max_size=2))
    bodies = [draw(st.lists(body, min_size=1, max_size=3)) for _ in range(atoms)]
    positions = draw(st.lists(st.integers(0, CHOICES), min_size=atoms, max_size=atoms))
    needed = draw(st.sets(st.integers(0, atoms - 1), min_size=1))
    return bodies, positions, needed


def kleene(bodies: list[list[Body]], world: tuple[bool, ...]) -> list[bool]:
    """The least model of the system in one world of the choices."""
    true = [False] * len(bodies)
    changed = True
    while changed:
        changed = False
        for atom, atom_bodies in enumerate(bodies):
            if not true[atom] and any(all(world[c] for c in cs) and all(true[a] for a in xs)
                                      for cs, xs in atom_bodies):
                true[atom] = changed = True
    return true


@settings(max_examples=300)
@given(systems())
def test_least_solution_is_the_least_model_in_every_world(
        system: tuple[list[list[Body]], list[int], set[int]]) -> None:
    bodies, positions, needed = system
    bdd = BDD()
    choice_level: list[int] = []
    atom_level: dict[int, int] = {}
    for position in range(CHOICES + 1):
        for atom, at in enumerate(positions):
            if at == position:
                atom_level[atom] = bdd.add_var()
        if position < CHOICES:
            choice_level.append(bdd.add_var())
    equations = {
        atom: bdd.disjoin(bdd.conjoin([bdd.var(choice_level[c]) for c in cs]
                                      + [bdd.var(atom_level[a]) for a in xs])
                          for cs, xs in atom_bodies)
        for atom, atom_bodies in enumerate(bodies)}
    deps = {atom: {a for _, xs in atom_bodies for a in xs}
            for atom, atom_bodies in enumerate(bodies)}
    final = least_solution(bdd, equations, deps, atom_level, needed)
    assert set(final) == needed
    for atom in needed:
        assert not bdd.support(final[atom]) & set(atom_level.values())
    for world in itertools.product([False, True], repeat=CHOICES):
        assignment = [False] * bdd.num_vars
        for c, level in enumerate(choice_level):
            assignment[level] = world[c]
        model = kleene(bodies, world)
        for atom in needed:
            assert bdd.evaluate(final[atom], assignment) == model[atom]
