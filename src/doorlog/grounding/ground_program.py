"""The relevant ground program: what grounding hands to the compilation layer.

A ground program is an AND-OR graph over integer node ids (from 1):

- a *choice* node is a Boolean random variable: an independent probabilistic
  fact, or one head of an annotated disjunction (then it belongs to a
  ``ChoiceGroup``, of which exactly one member - or the implicit "none" - is true);
- an *atom* node is the disjunction of its bodies; a body is a tuple of
  literals (a conjunction); a literal is a node id, negative for negation.

The empty body is ``TRUE``; an atom without bodies is false.  Atom nodes may
form cycles (positive ones only: the grounder rejects negative cycles); their
meaning is the least model in every possible world.

>>> gp = GroundProgram()
>>> rain = gp.add_choice(0.3, "rain")
>>> wet = gp.atom_node("wet")
>>> gp.add_body(wet, (rain,))
>>> list(gp.bodies[wet])
[(1,)]
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from doorlog.errors import InvalidValue, Location

if TYPE_CHECKING:
    from doorlog.grounding.clausedb import Clause

TRUE: tuple[int, ...] = ()
"""The empty conjunction."""

CERTAIN = 0
"""The literal the grounder gives an atom true in every world (no node stands for it)."""

PROBABILITY_SLACK = 1e-9
"""How far an annotated disjunction may sum above 1 before it is rejected (float noise)."""


@dataclass
class Choice:
    """A Boolean random variable of the ground program."""

    probability: float
    label: object
    """What it stands for (a ground fact, or an AD head), for messages and output."""
    group: int | None = None
    """Index of its ``ChoiceGroup`` if it is the head of an annotated disjunction."""
    source: Clause | None = None
    """The clause it comes from."""
    parameter: Hashable | None = None
    """The learnable parameter it takes its probability from (see
    :func:`~doorlog.grounding.clausedb.parameter_key`): the learner ties choices by it."""


@dataclass
class ChoiceGroup:
    """The heads of one ground instance of an annotated disjunction."""

    members: list[int] = field(default_factory=list)
    location: Location | None = None

    def remainder(self, choices: dict[int, Choice]) -> float:
        """Probability that none of the reached heads is chosen."""
        return 1.0 - sum(choices[m].probability for m in self.members)


class GroundProgram:
    """Nodes, bodies and choice groups; built incrementally by the grounder."""

    def __init__(self) -> None:
        self.choices: dict[int, Choice] = {}
        self.bodies: dict[int, dict[tuple[int, ...], None]] = {}
        """Per atom node, its bodies as an insertion-ordered set."""
        self.atom_labels: dict[int, object] = {}
        self.rule_bodies: dict[int, dict[tuple[int, ...], None]] = {}
        """Per choice of a probabilistic rule or AD head, the bodies it was
        chosen under (the learner estimates its parameter given them)."""
        self.groups: list[ChoiceGroup] = []
        self._atoms: dict[object, int] = {}
        self._next_id = 1

    def extended(self) -> GroundProgram:
        """A copy to add atoms to, leaving this program as it is.

        The copy has its own atom tables and shares the choices, groups and
        rule bodies, so add atoms (and bodies of the new atoms) to it, not choices.
        """
        copy = GroundProgram()
        copy.choices = self.choices
        copy.groups = self.groups
        copy.rule_bodies = self.rule_bodies
        copy.bodies = dict(self.bodies)
        copy.atom_labels = dict(self.atom_labels)
        copy._atoms = dict(self._atoms)
        copy._next_id = self._next_id
        return copy

    @property
    def size(self) -> int:
        """How many nodes there are: their ids run from 1 to ``size``."""
        return self._next_id - 1

    def _new_id(self) -> int:
        node = self._next_id
        self._next_id += 1
        return node

    def add_choice(self, probability: float, label: object, group: int | None = None,
                   source: Clause | None = None, parameter: Hashable | None = None) -> int:
        node = self._new_id()
        self.choices[node] = Choice(probability, label, group, source, parameter)
        if group is not None:
            self.groups[group].members.append(node)
        return node

    def new_group(self, location: Location | None = None) -> int:
        self.groups.append(ChoiceGroup(location=location))
        return len(self.groups) - 1

    def atom_node(self, key: object) -> int:
        """The node of a ground atom (or of an auxiliary disjunction), made on first use."""
        node = self._atoms.get(key)
        if node is None:
            node = self._atoms[key] = self._new_id()
            self.bodies[node] = {}
            self.atom_labels[node] = key
        return node

    def add_body(self, atom: int, body: tuple[int, ...]) -> None:
        self.bodies[atom].setdefault(body)

    def add_rule_body(self, choice: int, body: tuple[int, ...]) -> None:
        self.rule_bodies.setdefault(choice, {})[tuple(dict.fromkeys(body))] = None

    def is_certain(self, atom: int) -> bool:
        """True if the atom has the empty body, i.e. holds in every world."""
        return TRUE in self.bodies[atom]

    def simplest_literal(self, node: int) -> int:
        """The literal an atom stands for once its definition is final.

        An atom whose only body is one literal is that literal, so equal
        answers reached through different wrappers (e.g. the instances of a
        findall/3 goal) get equal literals.  Only call this for atoms whose
        bodies can no longer grow.
        """
        lit = node
        for _ in range(len(self.bodies) + 1):
            bodies = self.bodies.get(abs(lit))
            if not bodies or len(bodies) != 1:
                return lit
            (body,) = bodies
            if len(body) != 1:
                return lit
            lit = body[0] if lit > 0 else -body[0]
        return node  # a cycle of single-literal atoms: keep the atom itself

    def check_groups(self) -> None:
        """Reject annotated disjunctions whose reached heads sum to more than 1."""
        for group in self.groups:
            total = sum(self.choices[m].probability for m in group.members)
            if total > 1.0 + PROBABILITY_SLACK:
                raise InvalidValue(
                    f"Annotated disjunction probabilities sum to {total!r}, more than 1",
                    group.location,
                )

    def children(self, node: int) -> list[int]:
        """The nodes a node's definition mentions (the group mates, for a choice)."""
        if node in self.choices:
            group = self.choices[node].group
            return [] if group is None else self.groups[group].members
        return [abs(lit) for body in self.bodies[node] for lit in body]

    def forced(self, literals: list[int]) -> tuple[set[int], set[int]]:
        """The nodes that the evidence literals make false, and those they make
        true, in every world where the literals hold (ProbLog's evidence propagation).

        Values spread down (a false atom's single-literal bodies are false, a
        true atom's only body is true) and falsity up: an atom is false when no
        proof survives, even through cycles (the atoms outside the least model
        in which every unforced choice is true).  Linear in the program's size:
        each node spreads its value once, and each body waits for its atoms.
        One round of each suffices: an unsupported atom's bodies are all dead,
        so it has nothing to spread down.
        """
        false_nodes: set[int] = set()
        true_nodes: set[int] = set()
        pending = [abs(lit) for lit in literals if _force(lit, True, false_nodes, true_nodes)]
        while pending:
            node = pending.pop()
            bodies = self.bodies.get(node)
            if not bodies:
                continue
            if node in false_nodes:
                pending += [abs(body[0]) for body in bodies if len(body) == 1
                            and _force(body[0], False, false_nodes, true_nodes)]
            if node in true_nodes and len(bodies) == 1:
                pending += [abs(lit) for lit in next(iter(bodies))
                            if _force(lit, True, false_nodes, true_nodes)]
        possible = self._possible(false_nodes, true_nodes)
        false_nodes.update(atom for atom in self.bodies if atom not in possible)
        return false_nodes, true_nodes

    def _possible(self, false_nodes: set[int], true_nodes: set[int]) -> set[int]:
        """Atoms with a proof when every choice not forced false is true.

        A body waits for its atoms (the count of those not yet possible); an atom
        is possible once one of its bodies waits for none.
        """
        possible: set[int] = set()
        ready: list[int] = []
        missing: dict[tuple[int, int], int] = {}
        waiting: dict[int, list[tuple[int, int]]] = {}
        for atom, bodies in self.bodies.items():
            if atom in false_nodes:
                continue
            for index, body in enumerate(bodies):
                needs = self._needs(body, false_nodes, true_nodes)
                if needs is None:
                    continue
                if not needs:
                    ready.append(atom)
                    break
                missing[atom, index] = len(needs)
                for node in needs:
                    waiting.setdefault(node, []).append((atom, index))
        while ready:
            atom = ready.pop()
            if atom in possible:
                continue
            possible.add(atom)
            for key in waiting.get(atom, ()):
                missing[key] -= 1
                if not missing[key]:
                    ready.append(key[0])
        return possible

    def _needs(self, body: tuple[int, ...], false_nodes: set[int],
               true_nodes: set[int]) -> set[int] | None:
        """The atoms a body needs, or None if a forced value kills it."""
        needs = set()
        for lit in body:
            node = abs(lit)
            if node in (true_nodes if lit < 0 else false_nodes):
                return None
            if lit > 0 and node not in self.choices:
                needs.add(node)
        return needs

    def to_networkx(self, nodes: list[int] | None = None,
                    names: dict[int, str] | None = None) -> Any:
        """The AND-OR graph (of ``nodes``, all by default) as a ``networkx.DiGraph``.

        A node has ``kind`` (``"choice"`` or ``"atom"``) and ``label`` (``names``'
        entry, else its label's text); a choice also has ``probability`` and
        ``group`` (its AD's index, or None).  An edge goes from an atom to each
        node its bodies use, with ``body`` (the body's index) and ``negated``.
        networkx is imported here only, so grounding never pays for it.
        """
        import networkx as nx

        graph = nx.DiGraph()
        names = names or {}
        for node in sorted([*self.choices, *self.bodies]) if nodes is None else nodes:
            if node in self.choices:
                choice = self.choices[node]
                graph.add_node(node, kind="choice", label=names.get(node, str(choice.label)),
                               probability=choice.probability, group=choice.group)
                continue
            graph.add_node(node, kind="atom",
                           label=names.get(node, str(self.atom_labels.get(node, node))))
            for index, body in enumerate(self.bodies[node]):
                for lit in body:
                    graph.add_edge(node, abs(lit), body=index, negated=lit < 0)
        return graph

    def relevant_nodes(self, roots: list[int]) -> list[int]:
        """Every node reachable from the roots, in depth-first discovery order."""
        seen: dict[int, None] = {}
        stack = list(reversed(roots))
        while stack:
            node = stack.pop()
            if node in seen:
                continue
            seen[node] = None
            stack.extend(reversed([c for c in self.children(node) if c not in seen]))
        return list(seen)


def _force(lit: int, value: bool, false_nodes: set[int], true_nodes: set[int]) -> bool:
    """Record that a literal has a value in every world; False if already known."""
    target = true_nodes if (lit > 0) == value else false_nodes
    if abs(lit) in target:
        return False
    target.add(abs(lit))
    return True
