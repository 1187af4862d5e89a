"""A formula as CNF: Tseitin gates for the atoms, cycles broken exactly first.

Literals are ints ``2 * var`` (true) and ``2 * var + 1`` (false), so ``lit ^ 1``
negates and lists indexed by literal replace dicts.  The constants are
``TRUE = -1`` and ``FALSE = -2``, chosen so that ``^ 1`` negates them too.
Variables ``0 .. input_count - 1`` are the formula's own; the others are
auxiliary gate outputs.

Every gate is an AND over literals (an OR is a negated AND of negations),
hash-consed, and encoded with the full equivalence ``g <=> l1 & ... & lk``,
never one direction only: each auxiliary variable is then a function of the
formula's variables, which is what lets the d-DNNF compiler drop auxiliary
literals from its circuit (replace them by true) and still count exactly.
Only gates reachable from the roots and constraints get clauses.

A cyclic (positive) set of atoms needs its least model, which Tseitin
equivalences alone do not give (a loop could support itself).  Two exact
encodings, both of functional gates:

- ProbLog's proof unfolding (:class:`_Unfolding`): a copy of an atom per set
  of ancestors it may not use.  Small on the benchmark families and faster
  to compile than stages, but exponential in the worst case, so it runs
  under a budget (:class:`UnfoldBudget`).
- Past the budget, the stages of the immediate-consequence operator over the
  set: stage 0 is all false, stage ``k + 1`` evaluates the bodies over stage
  ``k``, and stage ``n`` is the least model (every stage that changes adds an
  atom).  Polynomial: at most ``n`` copies of the set's bodies.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from doorlog.kc import analysis
from doorlog.kc.formula import Formula

TRUE, FALSE = -1, -2
CyclicBodies = dict[int, list[tuple[int, list[int]]]]
"""Per atom of a cyclic set, its bodies as (literal of the rest, atoms of the set)."""
CopyKey = tuple[int, frozenset[int]]
"""A copy of an atom in proof unfolding: (atom, the ancestors it may not use)."""
PAIRWISE_LIMIT = 6
"""Exactly-one groups up to this size forbid pairs directly; larger ones use a prefix-OR chain."""


@dataclass
class CNF:
    """Clauses (at least two literals each), unit facts, and root assumptions."""

    input_count: int
    var_count: int
    clauses: list[tuple[int, ...]] = field(default_factory=list)
    units: list[int] = field(default_factory=list)
    roots: dict[str, list[int] | None] = field(default_factory=dict)
    """Per root the literals it assumes; None for a root that is false outright."""
    unsatisfiable: bool = False
    """An empty clause: every root is false."""
    constraint_clauses: list[int] = field(default_factory=list)
    """Ids of the clauses of the groups and indicators, part of every root."""
    gate_children: dict[int, tuple[int, ...]] = field(default_factory=dict)
    gate_clauses: dict[int, list[int]] = field(default_factory=dict)
    """Per gate variable, the ids of its Tseitin clauses."""

    def clauses_for(self, lits: list[int]) -> list[int]:
        """Ids of the clauses that matter under assumptions ``lits``.

        The constraints and the gates below them or below ``lits``: any other
        gate is a function of these variables that no clause constrains, so it
        would multiply the count by one, but would tie independent parts of
        the search together (a root with no literals would otherwise have to
        compile every atom of the formula).
        """
        ids = list(self.constraint_clauses)
        seeds = list(lits) + self.units
        seeds += [lit for cid in self.constraint_clauses for lit in self.clauses[cid]]
        stack = [lit >> 1 for lit in seeds if (lit >> 1) in self.gate_children]
        done: set[int] = set()
        while stack:
            var = stack.pop()
            if var not in done:
                done.add(var)
                ids += self.gate_clauses[var]
                stack.extend(kid >> 1 for kid in self.gate_children[var]
                             if (kid >> 1) in self.gate_children)
        ids.sort()
        return ids


@dataclass(frozen=True)
class UnfoldBudget:
    """How far proof unfolding of one cyclic set may go before stages take over.

    A set of n atoms gets at most ``copies + copies_per_atom * n`` copies,
    and finding their keys may visit at most ``work`` atoms.
    """

    copies: int = 4096
    copies_per_atom: int = 64
    work: int = 4_000_000


DEFAULT_UNFOLD = UnfoldBudget()


def encode(formula: Formula, unfold: UnfoldBudget = DEFAULT_UNFOLD) -> CNF:
    """The CNF of ``formula``: its constraints as clauses, its roots as assumptions."""
    return _Encoder(formula, unfold).cnf()


class _Encoder:
    """Builds the hash-consed gates of one formula, then its clauses."""

    def __init__(self, formula: Formula, unfold: UnfoldBudget):
        self.formula = formula
        self.unfold = unfold
        self.next_var = formula.variable_count
        self.gates: dict[tuple[int, ...], int] = {}
        self.children: dict[int, tuple[int, ...]] = {}
        """Per gate variable, the literals it is the conjunction of."""
        self.atoms: dict[int, int] = {}
        self.constraints: list[list[int]] = []

    # --- gates ---------------------------------------------------------------------

    def conj(self, lits: Iterable[int]) -> int:
        """The literal of the conjunction: a constant, a single literal or a (shared) gate."""
        kept: set[int] = set()
        for lit in lits:
            if lit == FALSE:
                return FALSE
            if lit != TRUE:
                kept.add(lit)
        if not kept:
            return TRUE
        if len(kept) == 1:
            return next(iter(kept))
        if any(lit ^ 1 in kept for lit in kept):
            return FALSE
        key = tuple(sorted(kept))
        gate = self.gates.get(key)
        if gate is None:
            gate = self.gates[key] = 2 * self.next_var
            self.children[self.next_var] = key
            self.next_var += 1
        return gate

    def disj(self, lits: Iterable[int]) -> int:
        return self.conj([lit ^ 1 for lit in lits]) ^ 1

    def literal(self, lit: int) -> int:
        """The CNF literal of a ground-program literal (an undefined node is false)."""
        node = abs(lit)
        var = self.formula.variable_of.get(node)
        value = 2 * var if var is not None else self.atoms.get(node, FALSE)
        return value ^ 1 if lit < 0 else value

    # --- atoms ---------------------------------------------------------------------

    def define_atoms(self) -> None:
        definitions = self.formula.definitions
        needed = analysis.needed_atoms(self.formula)
        sccs = analysis.strongly_connected_atoms(definitions)
        used = analysis.used_outside(self.formula, sccs, needed)
        for scc in sccs:
            cyclic = analysis.is_cyclic(definitions, scc)
            if cyclic:
                analysis.check_positive(definitions, scc)
            if needed.isdisjoint(scc):
                continue
            if not cyclic:
                self.atoms[scc[0]] = self.disj(
                    self.conj(self.literal(lit) for lit in body) for body in definitions[scc[0]])
                continue
            bodies = self._cyclic_bodies(scc)
            targets = [atom for atom in scc if atom in used]
            copies = _Unfolding(self, bodies).solve(targets)
            self.atoms.update(copies if copies is not None else self._unroll(scc, bodies))

    def _cyclic_bodies(self, scc: list[int]) -> CyclicBodies:
        """Per atom of the set, its bodies as (literal of the rest, atoms of the set)."""
        members = set(scc)
        bodies = {}
        for atom in scc:
            split = []
            for body in self.formula.definitions[atom]:
                outside = self.conj(self.literal(lit) for lit in body if lit not in members)
                if outside != FALSE:
                    split.append((outside, [lit for lit in body if lit in members]))
            bodies[atom] = split
        return bodies

    def _unroll(self, scc: list[int], bodies: CyclicBodies) -> dict[int, int]:
        """Stages of the consequence operator over the set, until they repeat or reach n."""
        stage = dict.fromkeys(scc, FALSE)
        for _ in range(len(scc)):
            following = {atom: self.disj(self.conj([outside, *(stage[b] for b in inside)])
                                         for outside, inside in bodies[atom])
                         for atom in scc}
            if following == stage:
                break
            stage = following
        return stage

    # --- constraints and clauses ---------------------------------------------------

    def add_groups(self) -> None:
        for group in self.formula.groups:
            lits = [2 * var for var in group]
            self.constraints.append(lits)
            if len(lits) <= PAIRWISE_LIMIT:
                self.constraints += [[a ^ 1, b ^ 1] for i, a in enumerate(lits)
                                     for b in lits[i + 1:]]
                continue
            prefix = lits[0]  # "some earlier member is true", as a chain of OR gates
            for i, lit in enumerate(lits[1:], 1):
                self.constraints.append([prefix ^ 1, lit ^ 1])
                if i < len(lits) - 1:
                    prefix = self.disj([prefix, lit])

    def add_indicators(self) -> None:
        for var, lit in self.formula.indicators:
            value = self.literal(lit)
            self.constraints += [[2 * var + 1, value], [2 * var, value ^ 1]]

    def cnf(self) -> CNF:
        self.define_atoms()
        self.add_groups()
        self.add_indicators()
        result = CNF(self.formula.variable_count, self.next_var)
        used: list[int] = []
        for clause in self.constraints:
            lits = _simplify(clause)
            if lits is None:
                continue
            if not lits:
                result.unsatisfiable = True
            elif len(lits) == 1:
                result.units.append(lits[0])
            else:
                result.constraint_clauses.append(len(result.clauses))
                result.clauses.append(lits)
            used += lits
        for name, body in self.formula.roots.items():
            assumed = [self.literal(lit) for lit in body]
            kept = None if FALSE in assumed else sorted({lit for lit in assumed if lit != TRUE})
            result.roots[name] = kept
            used += kept or []
        self._gate_clauses(used, result)
        return result

    def _gate_clauses(self, used: list[int], result: CNF) -> None:
        """The Tseitin clauses of every gate below the used literals."""
        clauses = result.clauses
        stack = [lit >> 1 for lit in used if (lit >> 1) in self.children]
        while stack:
            var = stack.pop()
            if var in result.gate_children:
                continue
            gate = 2 * var
            kids = self.children[var]
            result.gate_children[var] = kids
            result.gate_clauses[var] = list(range(len(clauses), len(clauses) + len(kids) + 1))
            clauses.extend((gate ^ 1, kid) for kid in kids)
            clauses.append((gate, *(kid ^ 1 for kid in kids)))
            stack.extend(kid >> 1 for kid in kids if (kid >> 1) in self.children)


class _Unfolding:
    """ProbLog's cycle breaking: copies of atoms whose proofs avoid their ancestors.

    The copy ``(atom, blocked)`` is ``atom`` in the least model of the set
    without the ``blocked`` atoms (a proof need never repeat an atom on a
    branch).  Only the blocked atoms on the border of what ``atom`` still
    reaches matter, so the key keeps just those, which is what keeps grids and
    social networks to thousands of copies.  Evaluated with an explicit stack;
    gives up (None) past the budgets, since the copies can be exponential.
    """

    def __init__(self, encoder: _Encoder, bodies: CyclicBodies):
        self.encoder = encoder
        self.bodies = bodies
        self.successors = {atom: {b for _, inside in split for b in inside}
                           for atom, split in bodies.items()}
        self.work = 0

    def _key(self, atom: int, blocked: frozenset[int]) -> CopyKey:
        seen = {atom}
        stack = [atom]
        border = set()
        while stack:
            for other in self.successors[stack.pop()]:
                if other in blocked:
                    border.add(other)
                elif other not in seen:
                    seen.add(other)
                    stack.append(other)
        self.work += len(seen)
        return atom, frozenset(border)

    def solve(self, targets: list[int]) -> dict[int, int] | None:
        """The literal of each target atom, or None past the budgets."""
        limits = self.encoder.unfold
        budget = limits.copies + limits.copies_per_atom * len(self.bodies)
        copies: dict[CopyKey, int] = {}
        children: dict[CopyKey, list[tuple[int, list[CopyKey | None]]]] = {}
        stack: list[CopyKey] = [(atom, frozenset()) for atom in targets]
        while stack:
            key = stack[-1]
            if key in copies:
                stack.pop()
                continue
            kids = children.get(key)
            if kids is None:
                if len(children) >= budget or self.work > limits.work:
                    return None
                atom, blocked = key
                inner = blocked | {atom}
                kids = children[key] = [
                    (outside, [None if b in inner else self._key(b, inner) for b in inside])
                    for outside, inside in self.bodies[atom]]
                stack.extend(k for _, keys in kids for k in keys if k is not None)
                continue
            conj = self.encoder.conj
            copies[key] = self.encoder.disj(
                conj([outside, *(FALSE if k is None else copies[k] for k in keys)])
                for outside, keys in kids)
            stack.pop()
        return {atom: copies[(atom, frozenset())] for atom in targets}


def _simplify(clause: list[int]) -> tuple[int, ...] | None:
    """The clause without false literals and duplicates; None if it always holds."""
    kept: set[int] = set()
    for lit in clause:
        if lit == TRUE:
            return None
        if lit != FALSE:
            kept.add(lit)
    if any(lit ^ 1 in kept for lit in kept):
        return None
    return tuple(sorted(kept))
