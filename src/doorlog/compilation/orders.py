"""Variable orders for knowledge compilation, from the ground program's structure.

A BDD's size depends on its variable order more than on anything else, and
no single heuristic suits every program, so :mod:`doorlog.compilation.portfolio`
tries several orders under node budgets:

- ``deepest``: far from the roots first, choices ranked by the atoms they
  link, then refined by centre-of-gravity placement (below).  Base cases of
  a recursion (the edges next to a path's target, the first rungs of a
  noisy-or ladder) sit at the top of the BDD, where the partial results
  built from them are combined first.
- ``discovery``: depth-first discovery order of the relevant nodes.
- ``zipper``: depth-first, but the topmost atoms take turns (noisy-ors of
  shared causes, as in learning).

Every order keeps the heads of one annotated disjunction adjacent.

>>> from doorlog.grounding.ground_program import GroundProgram
>>> gp = GroundProgram()
>>> a, b = gp.add_choice(0.5, "a"), gp.add_choice(0.5, "b")
>>> q, r = gp.atom_node("q"), gp.atom_node("r")
>>> gp.add_body(q, (a, r))
>>> gp.add_body(r, (b,))
>>> names = lambda order: [gp.choices[c].label for c in choice_order(gp, [q, a, r, b], [q], order)]
>>> names("discovery"), names("deepest")
(['a', 'b'], ['b', 'a'])
"""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Collection, Mapping

from doorlog.errors import InvalidArgument
from doorlog.grounding.ground_program import GroundProgram
from doorlog.kc.analysis import wrapped_node

ORDERS = ("deepest", "discovery", "zipper")

PLACEMENT_ROUNDS = 20
"""Rounds of centre-of-gravity placement (the best order seen is kept)."""


def choice_order(program: GroundProgram, nodes: list[int], starts: list[int],
                 order: str) -> list[int]:
    """The choice nodes among ``nodes`` in variable order (an AD's heads at its first)."""
    if order not in ORDERS:
        raise InvalidArgument(f"Unknown variable order {order!r}; expected one of {ORDERS}")
    starts = starts or nodes[:1]
    if order == "discovery":
        ranked = nodes
    elif order == "zipper":
        ranked = _zipper(program, starts)
    else:
        ranked = _deepest(program, starts)
    return _below_dominators(program, nodes, _choice_sequence(program, ranked + nodes))


def breadth_first(program: GroundProgram, starts: list[int]) -> list[int]:
    """Every node reachable from ``starts``, in breadth-first order."""
    seen = dict.fromkeys(starts)
    queue = deque(seen)
    while queue:
        for child in program.children(queue.popleft()):
            if child not in seen:
                seen[child] = None
                queue.append(child)
    return list(seen)


# --- deepest ----------------------------------------------------------------------------

def _deepest(program: GroundProgram, starts: list[int]) -> list[int]:
    """Choices ranked by the breadth-first positions of the atoms they link, farthest first.

    An atom *links* the choices of its own bodies and the choices beside it
    in the bodies it occurs in (wrapper atoms of probabilistic facts are
    looked through).  Ranking a choice by its linked atoms keeps choices that
    link the same atoms adjacent, such as the two directions ``edge(x,y)``
    and ``edge(y,x)`` of a grid, which plain reverse breadth-first order put a
    whole layer apart.
    """
    reached = breadth_first(program, starts)
    position = {node: i for i, node in enumerate(reached)}
    links = _atom_links(program, reached)
    linked_by: dict[int, list[int]] = {}
    for atom, choices in links.items():
        for choice in choices:
            linked_by.setdefault(choice, []).append(position[atom])

    def rank(node: int) -> tuple[int, ...]:
        return (*sorted(linked_by.get(node, ()), reverse=True), position[node])

    ranked = [node for node in sorted(reached, key=rank, reverse=True)
              if node in program.choices]
    return _centre_of_gravity(ranked, [c for c in links.values() if len(c) > 1])


def _atom_links(program: GroundProgram, reached: list[int]) -> dict[int, set[int]]:
    """Per atom, the choices of its bodies and the choices beside it in other bodies."""
    links: dict[int, set[int]] = {}
    for atom in reached:
        if atom in program.choices or wrapped_node(program.bodies, atom) != atom:
            continue
        for body in program.bodies[atom]:
            members = [wrapped_node(program.bodies, abs(lit)) for lit in body]
            choices = {m for m in members if m in program.choices}
            for member in [atom, *members]:
                if member not in program.choices:
                    links.setdefault(member, set()).update(choices)
    return links


def _centre_of_gravity(order: list[int], groups: list[set[int]]) -> list[int]:
    """Refine ``order`` by FORCE placement, keeping the order of least total span.

    FORCE (Aloul, Markov and Sakallah, GLSVLSI 2003) moves each variable to
    the mean centre of the groups it belongs to, then re-sorts; the total
    span of the groups approximates the BDD's width.  The groups here are the
    atoms' linked choices.  On random social networks it narrows the order
    a lot; on grids the breadth-first rank is already the best and is kept.

    Hubs, choices in far more groups than the rest (the class of a Naive
    Bayes model, which every feature's CPT reads), stay where the ranking put
    them: FORCE would pull them to the middle, the least span, but every
    group above a hub then has to be remembered once per value of the hub.
    The rounds stop early at a fixed point (a chain's order is one at once).
    """
    members = [list(g) for g in groups]
    position = {node: i for i, node in enumerate(order)}
    hubs = _hubs(members)
    best, best_span = order, _span(position, members)
    for _ in range(PLACEMENT_ROUNDS):
        total = dict.fromkeys(position, 0.0)
        count = dict.fromkeys(position, 0)
        for group in members:
            centre = sum(position[v] for v in group) / len(group)
            for v in group:
                total[v] += centre
                count[v] += 1
        moved = sorted(position, key=lambda v: (
            total[v] / count[v] if count[v] and v not in hubs else position[v], position[v]))
        if moved == list(position):
            break  # a fixed point: every later round would give the same order
        position = {node: i for i, node in enumerate(moved)}
        span = _span(position, members)
        if span < best_span:
            best, best_span = moved, span
    return best


HUB_DEGREE = 3
"""A hub is in at least this many times as many groups as the median choice."""


def _hubs(groups: list[list[int]]) -> set[int]:
    degree: dict[int, int] = {}
    for group in groups:
        for v in group:
            degree[v] = degree.get(v, 0) + 1
    if not degree:
        return set()
    median = sorted(degree.values())[len(degree) // 2]
    return {v for v, d in degree.items() if d >= HUB_DEGREE * median}


def _span(position: dict[int, int], groups: list[list[int]]) -> int:
    return sum(max(position[v] for v in g) - min(position[v] for v in g) for g in groups)


# --- zipper -----------------------------------------------------------------------------

def _zipper(program: GroundProgram, starts: list[int]) -> list[int]:
    """Depth-first discovery, but the topmost atoms take turns, one body each.

    Several observed atoms that share children (noisy-ors of the same causes)
    then meet each shared child together: child 1 with every atom's rule
    choice for it, then child 2, and so on, which keeps the BDD as narrow as
    the number of those atoms.  "Topmost" are the starts no other start
    reaches.
    """
    below: set[int] = set()
    for start in starts:
        below.update(n for n in breadth_first(program, [start])[1:])
    tops = [n for n in dict.fromkeys(starts) if n not in below] or starts[:1]
    seen: dict[int, None] = dict.fromkeys(tops)
    turns = [iter(_body_children(program, top)) for top in tops]
    while turns:
        waiting = []
        for turn in turns:
            children = next(turn, None)
            if children is not None:
                waiting.append(turn)
                _discover(program, children, seen)
        turns = waiting
    return list(seen)


def _body_children(program: GroundProgram, node: int) -> list[list[int]]:
    if node in program.choices:
        return [program.children(node)]
    return [[abs(lit) for lit in body] for body in program.bodies[node]]


def _discover(program: GroundProgram, nodes: list[int], seen: dict[int, None]) -> None:
    """Depth-first discovery order below ``nodes`` (iterative)."""
    stack = list(reversed(nodes))
    while stack:
        node = stack.pop()
        if node not in seen:
            seen[node] = None
            stack.extend(reversed([c for c in program.children(node) if c not in seen]))


def _below_dominators(program: GroundProgram, nodes: list[int],
                      sequence: list[int]) -> list[int]:
    """``sequence`` with each choice moved just below the choices that dominate it.

    A choice ``a`` *dominates* ``b`` if every body ``b`` occurs in has ``a``
    too, and ``a`` occurs in more bodies of that body's atom (one disjunction)
    or, for a head of an annotated disjunction, in more bodies overall (a
    naive-Bayes class above its features' rules).  A probabilistic fact shared
    by the rules of many atoms, as a topic by its words in a noisy-or,
    dominates nothing there: hanging each word's rules below their own topics
    would spread every word over the whole order, while what hangs below an
    AD head follows the whole group, in order.  A disjunction of bodies is narrow
    when the dominating choices are decided first: below them each body is
    a few choices away from true.  Above them, the BDD must remember which
    dominated choices hold until the dominating ones say which body matters.
    The choice of each ground instance of a probabilistic rule is drawn per
    substitution of all the rule's variables, so it occurs in one body:
    ``0.25::g :- c(X), findall(Y, b(Y), L).`` has one per (X, L), each in a
    body with every ``b(Y)`` and one ``c(X)``, and with the ``b(Y)`` at the
    bottom its BDD was exponential in their number.  Ranking by linked
    atoms (``deepest``) cannot see this: all of them link the same atom.

    The result is the preorder of the forest in which each dominated choice
    hangs below the lowest of its dominators, siblings in ``sequence``'s
    order; choices that nothing dominates (every choice of a body with one
    choice, as in path and social-network recursions) keep their order.
    Choices of an annotated disjunction are not moved, and what hangs below
    one of them follows the whole group.
    """
    bodies = [(atom, members) for atom, members in _body_choices(program, nodes)
              if len(members) > 1]
    occurrences = Counter(member for _, members in bodies for member in members)
    within = Counter((atom, member) for atom, members in bodies for member in members)
    in_group = {member for _, members in bodies for member in members
                if program.choices[member].group is not None}
    dominators: dict[int, set[int]] = {}
    for atom, members in bodies:
        same_atom = _more_frequent(members, {m: within[atom, m] for m in members}, members)
        by_group = _more_frequent(members, occurrences, in_group)
        for member in members:
            if member in in_group:
                continue
            higher = same_atom[member] | by_group[member]
            if member in dominators:
                dominators[member] &= higher
            else:
                dominators[member] = higher
    if not any(dominators.values()):
        return sequence
    rank = {node: i for i, node in enumerate(sequence)}
    key: dict[int, tuple[int, ...]] = {}
    anchor: dict[int, tuple[int, ...]] = {}
    groups = {group for n in sequence if (group := program.choices[n].group) is not None}
    for group in groups:
        members = program.groups[group].members
        for index, member in enumerate(members):
            key[member] = (rank[members[0]], index)
            anchor[member] = (rank[members[0]], len(members))
    for node in sorted((n for n in sequence if n not in key),
                       key=lambda n: (-occurrences.get(n, 0), rank[n])):
        above = dominators.get(node)
        key[node] = (max(anchor[d] for d in above) if above else ()) + (rank[node],)
        anchor[node] = key[node]
    return sorted(sequence, key=key.__getitem__)


def _more_frequent(members: list[int], count: Mapping[int, int],
                   eligible: Collection[int]) -> dict[int, set[int]]:
    """Per member, the ``eligible`` members that ``count`` more often."""
    above: dict[int, set[int]] = {}
    more: set[int] = set()
    pending: list[int] = []  # members of the current count
    for member in sorted(members, key=count.__getitem__, reverse=True):
        if pending and count[pending[0]] > count[member]:
            more.update(m for m in pending if m in eligible)
            pending.clear()
        pending.append(member)
        above[member] = set(more)
    return above


def _body_choices(program: GroundProgram, nodes: list[int]) -> list[tuple[int, list[int]]]:
    """Per body of the atoms among ``nodes``, its atom and the choices it tests (through
    wrappers)."""
    found = []
    for atom in nodes:
        if atom in program.choices:
            continue
        for body in program.bodies[atom]:
            members = dict.fromkeys(wrapped_node(program.bodies, abs(lit)) for lit in body)
            found.append((atom, [m for m in members if m in program.choices]))
    return found


def _choice_sequence(program: GroundProgram, ranked: list[int]) -> list[int]:
    """Choice nodes in the order they get variables: a whole AD group at its first head."""
    sequence: dict[int, None] = {}
    for node in ranked:
        choice = program.choices.get(node)
        if choice is not None and node not in sequence:
            members = [node] if choice.group is None else program.groups[choice.group].members
            sequence.update(dict.fromkeys(members))
    return list(sequence)
