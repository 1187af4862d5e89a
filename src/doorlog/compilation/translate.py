"""From (an independent part of) a ground program to the compilers' ``Formula``.

Every atom node keeps its bodies as a definition; every choice node becomes a
variable, numbered in one of the variable orders of :mod:`.orders`.
Independent facts weigh (1 - p, p).  Annotated disjunctions use ProbLog's
encoding: head i is a variable with weight (1, p_i), a "none" variable weighs
(1, 1 - sum p_i) when the heads reached sum to less than 1, and exactly one
variable of the group is true.

Each variable's label says what it stands for (a :class:`ChoiceVariable`,
:class:`ObservedVariable` or :class:`NoneVariable`); the learner and the
circuit cache read them, the compilers only print them.  They are typed
NamedTuples, not dataclasses: every query defines them at start-up, where a
frozen dataclass costs several times as much (benchmarks/README.md, "Start-up").
Being tuples, labels of two classes can compare equal: tell them apart by
class, as every reader here does.

>>> from doorlog.grounding.ground_program import GroundProgram
>>> gp = GroundProgram()
>>> rain = gp.add_choice(0.3, "rain")
>>> wet = gp.atom_node("wet")
>>> gp.add_body(wet, (rain,))
>>> formula = formula_for(gp, [wet, rain], {"q": (wet,)}, observed=(wet,))
>>> formula.labels, formula.weights
([ChoiceVariable(node=1, name='rain'), ObservedVariable(literal=2)], [(0.7, 0.3), (1.0, 1.0)])
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from doorlog.compilation.orders import breadth_first, choice_order
from doorlog.grounding.ground_program import GroundProgram
from doorlog.kc.analysis import cyclic_atoms
from doorlog.kc.formula import Body, Formula

NO_REMAINDER = 1e-12
"""An AD whose reached heads sum to within this of 1 gets no "none" variable."""


class ChoiceVariable(NamedTuple):
    """A choice node of the ground program: a probabilistic fact or an AD head."""

    node: int
    name: object
    """The choice's label (the ground fact or head it stands for)."""

    def __str__(self) -> str:
        return str(self.name)


class ObservedVariable(NamedTuple):
    """The indicator of an observed literal: constrained equal to it, weighted by the data."""

    literal: int

    def __str__(self) -> str:
        return f"observed({self.literal})"


class NoneVariable(NamedTuple):
    """The implicit "none of the reached heads" of a ground annotated disjunction."""

    group: int
    """The index of the ground program's choice group."""

    def __str__(self) -> str:
        return f"none({self.group})"


def formula_for(program: GroundProgram, nodes: list[int], roots: dict[str, Body],
                order: str = "deepest", observed: Sequence[int] = (),
                kept: Sequence[int] = ()) -> Formula:
    """The formula over ``nodes`` (closed under dependencies, in depth-first order).

    The definitions of the roots' atoms, of the observed atoms and of ``kept``
    (atoms a caller reads from the definitions, such as queries evaluated in
    the least model of a world) stay in the formula; other one-body atoms
    may be spliced into their user (:func:`inline_conjunctions`).

    The variable order (see :mod:`.orders`) starts from the observed atoms
    if there are any (they carry the structure; other roots then only add to
    it), else from the roots.  Each ``observed`` literal gets an indicator
    variable, placed right after the last variable its definition depends
    on, where the BDD of the equivalence stays narrow.
    """
    formula = Formula(roots=dict(roots), order=order)
    definitions = {node: list(program.bodies[node]) for node in nodes
                   if node not in program.choices}
    keep = set(map(abs, observed)) | set(map(abs, kept)) | {
        abs(lit) for lits in roots.values() for lit in lits}
    cyclic = cyclic_atoms(definitions)
    factored = factor_common_literals(definitions, cyclic, program.size + 1)
    formula.definitions = inline_conjunctions(factored, keep, cyclic)
    starts = [abs(lit) for lit in observed] or [
        abs(lit) for lits in roots.values() for lit in lits]
    choices = choice_order(program, nodes, starts, order)
    position = {node: i for i, node in enumerate(choices)}
    after: dict[int, list[int]] = {}
    for lit in observed:
        cone = [position[n] for n in breadth_first(program, [abs(lit)]) if n in position]
        after.setdefault(max(cone, default=-1), []).append(lit)
    for atom in after.get(-1, []):
        _add_indicator(formula, atom)
    for i, node in enumerate(choices):
        if node not in formula.variable_of:
            _add_choice(formula, program, node)
        for atom in after.get(i, []):
            _add_indicator(formula, atom)
    return formula


def factor_common_literals(definitions: dict[int, list[Body]], cyclic: set[int],
                           first_free: int) -> dict[int, list[Body]]:
    """``definitions`` with the literals all of an acyclic atom's bodies share taken out.

    ``h :- a, x. h :- a, y.`` becomes ``h :- a, h'.`` and ``h' :- x. h' :- y.``,
    the new atoms numbered from ``first_free``; a body of common literals
    only absorbs the others (``h :- a. h :- a, x.`` is ``h :- a.``).  Why: a
    recursion after a choice of alternatives (``p(N) :- s(N), p(M).`` and
    ``p(N) :- e(N), p(M).``, what ``(s(N) ; e(N)), p(M)`` grounds to) uses
    ``p(M)`` in two bodies, so it is never spliced, and every link of the
    chain was compiled on its own, each rebuilding the BDD below it;
    factored, ``p(M)`` has one body and one use, and
    :func:`inline_conjunctions` makes the chain one body.  ``(a ∧ x) ∨ (a ∧ y)
    = a ∧ (x ∨ y)`` keeps the least model, and each new atom is used once,
    positively, off every cycle, so no stratum changes.  The ``cyclic`` atoms
    keep their bodies: their equations are the same functions either way, and
    the BDD compiler places an atom's variable by the choices its bodies test.
    """
    result: dict[int, list[Body]] = {}
    fresh = first_free
    for atom, bodies in definitions.items():
        common = set(bodies[0]).intersection(*bodies[1:]) \
            if len(bodies) > 1 and atom not in cyclic else set()
        if not common:
            result[atom] = bodies
            continue
        shared = tuple(lit for lit in bodies[0] if lit in common)
        rests = [tuple(lit for lit in body if lit not in common) for body in bodies]
        if () in rests:
            result[atom] = [shared]
            continue
        result[atom] = [(*shared, fresh)]
        result[fresh] = rests
        fresh += 1
    return result


def inline_conjunctions(definitions: dict[int, list[Body]], kept: set[int],
                        cyclic: set[int]) -> dict[int, list[Body]]:
    """``definitions`` with every atom of one body, used once and positively, spliced in.

    Such an atom is a conjunction that only its one user needs, so its user's
    body can test its literals directly.  Built on its own, each link of a
    chain (``p(N) :- s(N), p(N-1).``) rebuilt the whole BDD below it: with
    ``s(N)`` under ``p(N-1)`` in the order, the conjunction costs the size of
    ``p(N-1)``, quadratic in all; spliced, the chain is one body of K
    literals, which the compilers conjoin in a balanced tree.  Unfolding a
    conjunction keeps the least model; atoms on a cycle (``cyclic``), atoms
    in ``kept`` (the roots' and observed atoms) and negated atoms are never
    spliced.
    Invariant: each spliced literal ends in exactly one body, so the result
    is no bigger than the input.
    """
    uses: dict[int, int] = {}
    negated: set[int] = set()
    for bodies in definitions.values():
        for body in bodies:
            for lit in body:
                uses[abs(lit)] = uses.get(abs(lit), 0) + 1
                if lit < 0:
                    negated.add(-lit)
    spliced = {atom for atom, bodies in definitions.items()
               if len(bodies) == 1 and uses.get(atom) == 1 and atom not in negated
               and atom not in kept and atom not in cyclic}
    if not spliced:
        return definitions
    return {atom: [_spliced(body, definitions, spliced) for body in bodies]
            for atom, bodies in definitions.items() if atom not in spliced}


def _spliced(body: Body, definitions: dict[int, list[Body]], spliced: set[int]) -> Body:
    """``body`` with the spliced atoms replaced by their literals (iteratively)."""
    if not spliced.intersection(body):
        return body
    out: dict[int, None] = {}
    stack = list(reversed(body))
    while stack:
        lit = stack.pop()
        if lit in spliced:
            stack.extend(reversed(definitions[lit][0]))
        else:
            out[lit] = None
    return tuple(out)


def _add_indicator(formula: Formula, lit: int) -> None:
    formula.indicators.append((formula.add_variable((1.0, 1.0), ObservedVariable(lit)), lit))


def _add_choice(formula: Formula, program: GroundProgram, node: int) -> None:
    choice = program.choices[node]
    if choice.group is None:
        p = choice.probability
        formula.variable_of[node] = formula.add_variable(
            (1.0 - p, p), ChoiceVariable(node, choice.label))
        return
    group = program.groups[choice.group]
    members = []
    for member in group.members:
        weight = (1.0, program.choices[member].probability)
        formula.variable_of[member] = formula.add_variable(
            weight, ChoiceVariable(member, program.choices[member].label))
        members.append(formula.variable_of[member])
    remainder = group.remainder(program.choices)
    if remainder > NO_REMAINDER:
        members.append(formula.add_variable((1.0, remainder), NoneVariable(choice.group)))
    formula.groups.append(members)
