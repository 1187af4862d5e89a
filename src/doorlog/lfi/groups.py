"""The E-step: examples that observe the same atoms share one compiled circuit.

Each observed atom gets an indicator variable constrained equal to it (see
:class:`~doorlog.kc.formula.Formula`); an example's values enter as indicator
weights, so every distinct example of a group is one row of a single
log-space pass (:mod:`doorlog.lfi.passes`: plain Python for a small group,
numpy batches for a big one), and nothing is recompiled when the parameters
change.

Expected counts.  A choice ``x`` of a learnable rule ``t::h :- B`` only
matters where its body ``B`` holds, so (as ProbLog does) its count is
``P(x, B | e)`` out of ``P(B | e)``.  Where ``B`` is false ``x`` touches no
atom and keeps its prior, so ``P(x, B | e) = P(x | e) - p (1 - P(B | e))``:
one downward pass gives every ``P(x | e)``, and each body gets an indicator
variable weighted (1, 1), whose marginal in the same pass is ``P(B | e)``.
A disjunction's implicit "none" choice stands for its heads that this ground
program never reached; its count is shared among them in proportion to their
probabilities.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from doorlog.compilation.cache import CircuitCache
from doorlog.compilation.translate import ChoiceVariable, NoneVariable, ObservedVariable
from doorlog.grounding.clausedb import Kind
from doorlog.grounding.ground_program import GroundProgram
from doorlog.kc.circuit import Circuit
from doorlog.kc.plain import PlainCircuit
from doorlog.lfi.parameters import Disjunction, Parameter
from doorlog.lfi.passes import PLAIN_CELLS, Expected, Layout, Mask, PlainPass
from doorlog.terms import Term

if TYPE_CHECKING:  # numpy is imported only for a group too big for the plain pass
    from doorlog.lfi.array_pass import ArrayPass


@dataclass
class Counts:
    """Expected counts of one E-step: numerators and supports per parameter."""

    hits: dict[Hashable, float] = field(default_factory=dict)
    support: dict[Hashable, float] = field(default_factory=dict)
    log_likelihood: float = 0.0

    def add(self, index: Hashable, hits: float, support: float) -> None:
        self.hits[index] = self.hits.get(index, 0.0) + hits
        self.support[index] = self.support.get(index, 0.0) + support


@dataclass
class _Variable:
    """How one formula variable is weighted: its choice, or its indicator column."""

    choice: int | None = None
    parameter: Hashable | None = None
    in_group: bool = False
    none_of: int | None = None
    """For a disjunction's "none" variable: the ground group it completes."""
    column: int | None = None
    """For an observed atom's indicator: its column in the rows (None: a body's probe)."""
    indicator: bool = False
    body: int | None = None
    """The indicator variable of the learnable choice's body, if it has one."""


class ExampleGroup:
    """The examples observing one set of atoms: one circuit, one row per distinct example.

    The group adds an auxiliary atom per learnable body to its own extension
    of the shared ground program (:meth:`GroundProgram.extended`), so groups
    never see each other's atoms.  The per-row arithmetic is a pass's
    (:mod:`doorlog.lfi.passes`), chosen by size unless ``backend`` names one.
    """

    def __init__(self, program: GroundProgram, literals: tuple[int, ...],
                 rows: Sequence[Sequence[int]], multiplicity: Sequence[float],
                 names: list[list[str]], parameters: Mapping[Hashable, Parameter],
                 knowledge: str, cache: CircuitCache, prefer: str | None = None,
                 atoms: tuple[Term, ...] = (), backend: str = "auto"):
        self.program = program.extended()
        self.atoms = atoms
        """The observed atoms, the columns of ``rows`` (``literals`` are theirs), to name
        them in messages (their literals if not given)."""
        self.rows = [tuple(row) for row in rows]
        """Per distinct example, per observed atom: 1 true, 0 false, -1 not observed."""
        self.multiplicity = [float(m) for m in multiplicity]
        self.names = names
        self.parameters = parameters
        bodies = self._body_literals(literals)
        probes = tuple(dict.fromkeys(lit for lit in bodies.values() if lit not in literals))
        nodes = self.program.relevant_nodes([abs(lit) for lit in literals + probes])
        self.circuit: Circuit = cache.compile(self.program, nodes, {"evidence": ()}, knowledge,
                                              literals + probes, prefer)
        self._plan = self._weight_plan(literals, bodies)
        self._literals = literals
        self._counted = [(var, item) for var, item in enumerate(self._plan)
                         if item.parameter is not None or item.none_of is not None]
        self._pass = self._make_pass(backend)

    def _make_pass(self, backend: str) -> PlainPass | ArrayPass:
        """The pass over this group's rows: plain up to ``PLAIN_CELLS`` rows x circuit
        edges (``"auto"``), or the one ``backend`` names."""
        plan = self._plan
        layout = Layout(len(plan), len(self._literals),
                        tuple((v, item.column) for v, item in enumerate(plan)
                              if item.indicator and item.column is not None),
                        tuple((v, item.in_group) for v, item in enumerate(plan)
                              if not item.indicator),
                        tuple((v, item.body) for v, item in self._counted))
        counted = self._relevance()
        if backend == "plain" or (backend == "auto" and len(self.rows)
                                  * self.circuit.size().edges <= PLAIN_CELLS):
            plain = PlainCircuit(*self.circuit.to_nnf(), len(plan))
            return PlainPass(plain, "evidence", layout, self.rows, self.multiplicity, counted)
        from doorlog.lfi.array_pass import ArrayPass

        return ArrayPass(self.circuit.flat, "evidence", layout, self.rows, self.multiplicity,
                         counted)

    def _relevance(self) -> list[tuple[bool, ...]] | None:
        """Per row, per counted variable: whether the row's own ground program has its
        choice (None: every row has every one).

        As in ProbLog, a ground instance counts for an example only if the
        example's observed atoms depend on it; rows that leave atoms out
        (a circuit shared by several observed-atom sets) skip the others.
        """
        if not any(-1 in row for row in self.rows):
            return None
        counted_of: dict[tuple[bool, ...], tuple[bool, ...]] = {}
        counted = []
        for row in self.rows:
            key = tuple(v >= 0 for v in row)
            if key not in counted_of:
                lits = [abs(lit) for lit, seen in zip(self._literals, key, strict=True) if seen]
                relevant = set(self.program.relevant_nodes(lits))
                counted_of[key] = tuple(self._in(item, relevant) for _, item in self._counted)
            counted.append(counted_of[key])
        return counted

    def _in(self, item: _Variable, relevant: set[int]) -> bool:
        if item.none_of is not None:
            return any(m in relevant for m in self.program.groups[item.none_of].members)
        return item.choice is None or item.choice in relevant

    def _body_literals(self, literals: tuple[int, ...]) -> dict[object, int]:
        """A literal for the body of each learnable rule choice (or AD instance).

        A body of one literal is that literal; a longer body, or several, get
        an auxiliary atom.  Each gets an indicator variable weighted (1, 1),
        whose marginal is P(body | e).
        """
        program = self.program
        found: dict[object, dict[tuple[int, ...], None]] = {}
        for node in program.relevant_nodes([abs(lit) for lit in literals]):
            key = self._body_key(node) if node in program.rule_bodies else None
            if key is not None:
                found.setdefault(key, {}).update(program.rule_bodies[node])
        bodies = {}
        for key, rests in found.items():
            if len(rests) == 1 and len(next(iter(rests))) == 1:
                bodies[key] = next(iter(rests))[0]
            elif () not in rests:
                bodies[key] = program.atom_node(("$lfi_body", key))
                for rest in rests:
                    program.add_body(bodies[key], rest)
        return bodies

    def _body_key(self, lit: int) -> object:
        choice = self.program.choices.get(lit)
        if choice is None or choice.source is None or choice.source.kind is Kind.FACT:
            return None
        if choice.source.kind is Kind.AD:
            return ("group", choice.group) if self._learns_group(choice.group) else None
        return ("choice", lit) if choice.parameter in self.parameters else None

    def _learns_group(self, group: int) -> bool:
        return any(self.program.choices[m].parameter in self.parameters
                   for m in self.program.groups[group].members)

    def _weight_plan(self, literals: tuple[int, ...],
                     bodies: dict[object, int]) -> list[_Variable]:
        formula = self.circuit.formula
        column = {lit: j for j, lit in enumerate(literals)}
        indicator = {lit: var for var, lit in formula.indicators}
        body_var = {key: indicator[lit] for key, lit in bodies.items()}
        plan = []
        for label in formula.labels:
            if isinstance(label, ObservedVariable):
                plan.append(_Variable(column=column.get(label.literal), indicator=True))
            elif isinstance(label, NoneVariable):
                plan.append(_Variable(none_of=label.group, in_group=True,
                                      body=body_var.get(("group", label.group))))
            else:
                assert isinstance(label, ChoiceVariable)
                choice = self.program.choices[label.node]
                index = choice.parameter
                key = (("group", choice.group) if choice.group is not None
                       else ("choice", label.node))
                plan.append(_Variable(label.node, index if index in self.parameters else None,
                                      choice.group is not None, body=body_var.get(key)))
        return plan

    # --- one E-step -----------------------------------------------------------------

    def _probability(self, node: int) -> float:
        choice = self.program.choices[node]
        parameter = self.parameters.get(choice.parameter)
        return parameter.value if parameter is not None else choice.probability

    def _none_probability(self, group: int) -> float:
        members = self.program.groups[group].members
        return max(0.0, 1.0 - sum(self._probability(m) for m in members))

    def probabilities(self) -> list[float]:
        """Per formula variable, the probability of its choice under the current
        parameter values (0 for indicators, which the rows weigh)."""
        p = [0.0] * len(self._plan)
        for var, item in enumerate(self._plan):
            if item.none_of is not None:
                p[var] = self._none_probability(item.none_of)
            elif not item.indicator:
                p[var] = self._probability(item.choice)
        return p

    def expectations(self, counts: Counts,
                     disjunctions: Mapping[Hashable, Disjunction]) -> Mask | None:
        """Add this group's expected counts; or, if some rows are impossible under
        the current parameters, add nothing and return which (a boolean mask)."""
        p = self.probabilities()
        found = self._pass.expected(p)
        if not isinstance(found, Expected):
            return found
        counts.log_likelihood += found.log_likelihood
        for (var, item), hits, support in zip(self._counted, found.hits, found.support,
                                              strict=True):
            if item.none_of is None:
                counts.add(item.parameter, hits, support)
            else:
                self._share_none(counts, item.none_of, hits, p[var], disjunctions)
        return None

    def impossible_reasons(self, rows: Mask) -> list[tuple[str, str]]:
        """(example, why) for each example of the rows in a mask: the first observed
        atom (in column order) that the earlier ones make impossible, found by
        weighing each row's growing prefixes of observations."""
        found = []
        p = self.probabilities()
        for i in (i for i, bad in enumerate(rows) if bad):
            row = self.rows[i]
            observed = [c for c, v in enumerate(row) if v >= 0]
            prefixes = [tuple(v if c in observed[:k + 1] else -1 for c, v in enumerate(row))
                        for k in range(len(observed))]
            log_z = self._pass.log_counts(prefixes, p)
            k = log_z.index(-math.inf)
            given = [self._observed(i, c) for c in observed[:k]]
            why = f"{self._observed(i, observed[k])} has probability 0" + (
                f" given {', '.join(given)}" if given else "")
            found += [(name, why) for name in self.names[i]]
        return found

    def _observed(self, row: int, column: int) -> str:
        """An observation as a literal: ``a`` or ``\\+a``."""
        atom = self.atoms[column] if self.atoms else f"literal {self._literals[column]}"
        return ("" if self.rows[row][column] else "\\+") + str(atom)

    def without(self, rows: Mask) -> ExampleGroup | None:
        """This group without the rows in a mask (None if no row is left)."""
        keep = [not bad for bad in rows]
        if not any(keep):
            return None
        group = copy.copy(self)
        group.rows = [row for row, k in zip(self.rows, keep, strict=True) if k]
        group.multiplicity = [m for m, k in zip(self.multiplicity, keep, strict=True) if k]
        group.names = [names for names, k in zip(self.names, keep, strict=True) if k]
        group._pass = self._pass.without(keep)
        return group

    def _share_none(self, counts: Counts, group: int, hits: float, p_none: float,
                    disjunctions: Mapping[Hashable, Disjunction]) -> None:
        """Give a "none" count to the unreached learnable heads of its disjunction."""
        members = self.program.groups[group].members
        reached = {self.program.choices[m].parameter for m in members}
        learnt = next((self.parameters[k] for k in reached if k in self.parameters), None)
        disjunction = disjunctions.get(learnt.disjunction) if learnt is not None else None
        if disjunction is None or p_none <= 0.0:
            return
        for key in disjunction.parameter_keys():
            if key not in reached and key in self.parameters:
                share = self.parameters[key].value / p_none
                counts.add(key, hits * share, 0.0)
