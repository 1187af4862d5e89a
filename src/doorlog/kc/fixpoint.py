"""Least fixpoints of cyclic atom sets by elimination (Bekic's lemma).

Each atom ``x`` of the set has an equation ``x = E_x``: a BDD over the
probabilistic variables and over one *atom variable* per atom of the set,
monotone in the atom variables (only positive literals can occur in a cycle).
For one equation the least solution is ``E_x[x := false]``: if
``E_x[false]`` holds in a world, so does ``E_x[true]``.  By Bekic's lemma the
least solution of the system is obtained one atom at a time, Gaussian-
elimination style: solve ``x`` in terms of the other atoms, substitute it
into the atoms that use it, go on with the smaller system, and finally
substitute back.  Every intermediate is an exact least solution of a
subsystem, unlike the iterates of TP-compilation, which are bounded-depth
approximations that are much bigger than the final functions.

Invariant: no equation mentions its own atom's variable.  It is restricted
away once at the start, and a solution substituted into a user is first
restricted at the user's variable: cheaper than restricting the user's
composed equation afterwards, since that composition first builds the part
of the user's own variable which the restriction then drops (the figures are
in ``benchmarks/README.md``).

Substitution is :meth:`BDD.compose`, one pass over ``f`` and ``g``, rather
than ``ite(g, f|x=1, f|x=0)``, which first builds both cofactors of all of
``f``, or ``f|x=0 OR (g AND f|x=1)`` (equal, as ``f`` is monotone in ``x``),
which builds more nodes again.
"""

from __future__ import annotations

import heapq

from doorlog.kc.bdd import BDD


def least_solution(bdd: BDD, equations: dict[int, int], deps: dict[int, set[int]],
                   level_of: dict[int, int], needed: set[int]) -> dict[int, int]:
    """The least solution for the ``needed`` atoms of ``x = equations[x]``.

    ``deps[x]`` over-approximates the atoms whose variables ``equations[x]``
    mentions; ``level_of[x]`` is the BDD level of the variable of atom ``x``.
    Atoms are eliminated greedily by the product of their users and their
    dependencies (a min-fill-like estimate of the work and of the new
    dependencies it creates), the needed atoms last, so that only their
    functions need substituting back.
    """
    eqs = {atom: bdd.restrict(f, {level_of[atom]: False}) if atom in deps[atom] else f
           for atom, f in equations.items()}
    deps = {atom: set(d) - {atom} for atom, d in deps.items()}
    users: dict[int, set[int]] = {atom: set() for atom in eqs}
    for atom, d in deps.items():
        for dep in d:
            users[dep].add(atom)

    def key(atom: int) -> tuple[bool, int, int]:
        return atom in needed, len(users[atom]) * len(deps[atom]), atom

    heap = [key(atom) for atom in eqs]
    heapq.heapify(heap)
    order: dict[int, None] = {}
    while heap:
        entry = heapq.heappop(heap)
        atom = entry[2]
        if atom not in order and entry == key(atom):  # else a stale entry
            touched = users[atom] | deps[atom]
            _eliminate(bdd, atom, eqs, deps, users, level_of)
            order[atom] = None
            for other in touched:
                heapq.heappush(heap, key(other))
    return _substitute_back(bdd, order, eqs, deps, level_of, needed)


def _eliminate(bdd: BDD, atom: int, eqs: dict[int, int], deps: dict[int, set[int]],
               users: dict[int, set[int]], level_of: dict[int, int]) -> None:
    """Substitute the solution of ``atom`` (its equation: see the invariant) into its users.

    Where the solution mentions a user's own variable, it is restricted
    there first: ``f[x := g][u := false] == f[x := g[u := false]]`` when
    ``f`` has no ``u``, so the user's equation never grows by the part of
    its own variable that its restriction would then drop.
    """
    solved = eqs[atom]
    own = deps[atom]
    for user in users[atom]:
        g = bdd.restrict(solved, {level_of[user]: False}) if user in own else solved
        eqs[user] = bdd.compose(eqs[user], level_of[atom], g)
        deps[user].discard(atom)
        deps[user] |= own - {user}
        for dep in own - {user}:
            users[dep].add(user)
    for dep in own:
        users[dep].discard(atom)
    users[atom] = set()


def _substitute_back(bdd: BDD, order: dict[int, None], eqs: dict[int, int],
                     deps: dict[int, set[int]], level_of: dict[int, int],
                     needed: set[int]) -> dict[int, int]:
    """Final functions of the needed atoms, the last eliminated first.

    The needed atoms are eliminated last, so when one is eliminated the
    atoms left in its equation are needed atoms eliminated after it, whose
    final functions are known by the time it is reached here.  The
    smallest of them are substituted first, while the function they go into
    is still small.
    """
    final: dict[int, int] = {}
    size: dict[int, int] = {}
    for atom in reversed(order):
        if atom in needed:
            f = eqs[atom]
            for dep in sorted(deps[atom], key=size.__getitem__):
                f = bdd.compose(f, level_of[dep], final[dep])
            final[atom] = f
            size[atom] = bdd.node_count([f])
    return final
