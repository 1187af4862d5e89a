"""The relevant ground program of the queries and evidence, as ``problog ground`` shows it.

The ground program is an AND-OR graph of choices and atoms
(:mod:`doorlog.grounding.ground_program`); this module names its nodes and
writes it out.  A probabilistic clause was ground into a choice and an atom
whose body holds that choice (``b :- a, '$choice'(b)``); a body that holds a
choice named like its atom is therefore printed back as the clause
``p::b :- a.`` (a fact's wrapper ``p::f :- choice`` as ``p::f.``), an
annotated disjunction's heads as one ``p1::h1; p2::h2 :- body.`` line.  A
choice no atom owns is printed as a fact of its label (``choice(C, label)``
where another such choice or an atom has that name); a rule's choice used by
several bodies of its atom (a disjunction in the rule) is printed once, over
an atom ``body(C)`` with a clause per body.  Internal atoms
(answers of open queries, helper goals) are named by the query they answer,
else ``node(N)``.

Formats: ``pl`` (ProbLog text), ``dot`` (Graphviz), ``cnf`` (DIMACS, the
d-DNNF compiler's exact encoding: Tseitin gates, cycles unfolded; comments
name the choice variables and the query and evidence literals) and ``json``.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from typing import Any

from doorlog.compilation.translate import formula_for
from doorlog.grounding.ground_program import CERTAIN, GroundProgram
from doorlog.inference import Observation

FORMATS = ("pl", "dot", "cnf", "json")
Body = tuple[int, tuple[int, ...]]
"""An atom and the literals of one of its bodies (or a choice's owner and the rest)."""
Owned = dict[int, Body]
RULE_CHOICE = "$choice"
"""The functor of the label the grounder gives the choice of a probabilistic rule's head."""


@dataclass
class Ground:
    """The part of a ground program that the queries and evidence depend on."""

    program: GroundProgram
    nodes: list[int]
    """Relevant nodes, in increasing id (grounding) order."""
    queries: dict[str, int | None]
    evidence: list[Observation]

    @classmethod
    def of(cls, program: GroundProgram, queries: dict[str, int | None],
           evidence: list[Observation]) -> Ground:
        roots = [abs(lit) for lit in queries.values() if lit] + [
            abs(o.literal) for o in evidence if o.literal]
        return cls(program, sorted(program.relevant_nodes(roots)), queries, evidence)

    def names(self) -> dict[int, str]:
        """A printable name per relevant node (see the module docstring)."""
        answers = {lit: name for name, lit in reversed(self.queries.items()) if lit and lit > 0}
        names = {}
        for node in self.nodes:
            if node in self.program.choices:
                label = self.program.choices[node].label
                head = _rule_head(label)
                names[node] = str(label if head is None else head)
                continue
            label = self.program.atom_labels.get(node)
            if label is not None and not isinstance(label, tuple):
                names[node] = str(label)
            else:
                names[node] = answers.get(node, f"node({node})")
        return names

    def _literal(self, lit: int, names: dict[int, str]) -> str:
        return names[lit] if lit > 0 else f"\\+{names[-lit]}"

    def to_pl(self) -> str:
        program, names = self.program, self.names()
        owned, plain = self._owned(names)
        self._unshare(names, owned)
        lines, done = [], set()
        for node in self.nodes:
            choice = program.choices.get(node)
            if choice is None or node in done:
                continue
            members = [node] if choice.group is None else [
                m for m in program.groups[choice.group].members if m in names]
            done.update(members)
            rests = {owned[m][1] if m in owned else None for m in members}
            if len(rests) == 1:
                lines.append(self._clause(members, owned, rests.pop(), names))
            else:  # heads chosen under different bodies: one line each
                lines += [self._clause([m], owned, owned.get(m, (0, None))[1], names)
                          + f"  % a head of annotated disjunction {choice.group}"
                          for m in members]
        lines += [f"{names[atom]} :- {', '.join(self._literal(b, names) for b in body)}."
                  if body else f"{names[atom]}." for atom, body in plain]
        lines += self._aliases(names)
        lines += [f"query({name})." for name in self.queries]
        lines += [f"evidence({o.name})." if o.value else f"evidence(\\+{o.name})."
                  for o in self.evidence]
        return "".join(f"{line}\n" for line in lines)

    def _owned(self, names: dict[int, str]) -> tuple[Owned, list[Body]]:
        """(choice -> (its atom, the rest of its body), the other clauses).

        A choice in one body of the atom named like it is printed back as
        ``p::atom :- rest.``; in several (a disjunction in the rule's body), as
        ``p::atom :- body(C).`` with a ``body(C) :- rest.`` clause per body,
        since one clause per body would make each a choice of its own.
        """
        program = self.program
        found: dict[int, list[Body]] = {}
        plain: list[Body] = []
        for atom in self.nodes:
            for body in program.bodies.get(atom, ()):
                choice = next((lit for lit in body if lit in program.choices and
                               names[lit] == names[atom]), None)
                if choice is None:
                    plain.append((atom, body))
                else:
                    found.setdefault(choice, []).append(
                        (atom, tuple(lit for lit in body if lit != choice)))
        owned = {}
        spare = max(self.nodes, default=0) + 1  # ids no node of the program has here
        for choice, uses in found.items():
            if len(uses) == 1:
                owned[choice] = uses[0]
                continue
            names[spare] = f"body({choice})"
            owned[choice] = (uses[0][0], (spare,))
            plain += [(spare, rest) for _, rest in uses]
            spare += 1
        return owned, plain

    def _unshare(self, names: dict[int, str], owned: Owned) -> None:
        """Rename the choices printed as facts of their label where another such
        choice or an atom has the same name (``choice(C, label)``): read back, each
        would otherwise stand for all of them."""
        facts = [n for n in self.nodes if n in self.program.choices and n not in owned]
        taken = Counter(names[n] for n in facts)
        taken.update(names[n] for n in self.nodes if n not in self.program.choices)
        for node in facts:
            if taken[names[node]] > 1:
                names[node] = f"choice({node},{names[node]})"

    def _aliases(self, names: dict[int, str]) -> list[str]:
        """Clauses for queries and evidence atoms that are not a node of their own name:
        the grounder gave them another node's literal (``q(1) :- z.``), or none (no proof:
        ``q :- fail.``; true in every world: ``q.``), as ProbLog shows them."""
        atoms = dict([*self.queries.items(), *((o.name, o.literal) for o in self.evidence)])
        lines = []
        for name, lit in atoms.items():
            if lit is None or lit == CERTAIN:
                lines.append(f"{name} :- fail." if lit is None else f"{name}.")
            elif lit < 0 or names[lit] != name:
                lines.append(f"{name} :- {self._literal(lit, names)}.")
        return lines

    def _clause(self, members: list[int], owned: Owned,
                rest: tuple[int, ...] | None, names: dict[int, str]) -> str:
        """``p1::h1; p2::h2 :- rest.`` for choices owned by atoms (or facts of their labels)."""
        heads = "; ".join(f"{self.program.choices[m].probability:.10g}::"
                          f"{names[owned[m][0]] if m in owned else names[m]}" for m in members)
        if not rest:
            return f"{heads}."
        return f"{heads} :- {', '.join(self._literal(lit, names) for lit in rest)}."

    def to_dot(self) -> str:
        """Choices as ellipses with their probability, atoms as OR diamonds over AND boxes."""
        names = self.names()
        lines = ["digraph ground {"]
        for node in self.nodes:
            label = json.dumps(names[node])[1:-1]
            choice = self.program.choices.get(node)
            if choice is not None:
                lines.append(f'  {node} [label="{label}\\n{choice.probability:.6g}", '
                             'shape=ellipse];')
                continue
            lines.append(f'  {node} [label="{label}", shape=diamond];')
            for i, body in enumerate(self.program.bodies[node]):
                target = f"b{node}_{i}"
                lines.append(f'  {target} [label="AND", shape=box];')
                lines.append(f"  {node} -> {target};")
                lines += [f"  {target} -> {abs(lit)}{' [style=dashed]' if lit < 0 else ''};"
                          for lit in body]
        return "\n".join(lines) + "\n}\n"

    def to_cnf(self) -> str:
        """DIMACS of the relevant program's formula; ``c`` lines name what the numbers are.

        The encoder is imported here: its package loads numpy, which a plain
        ``doorlog query`` never needs (its start-up would double).
        """
        from doorlog.kc.ddnnf.cnf import encode

        roots: dict[str, tuple[int, ...]] = {
            f"query {name}": (lit,) for name, lit in self.queries.items() if lit}
        roots |= {f"evidence {o.name}": (o.literal if o.value else -o.literal,)
                  for o in self.evidence if o.literal}
        formula = formula_for(self.program, self.nodes, roots)
        cnf = encode(formula)

        def dimacs(lit: int) -> int:
            return -((lit >> 1) + 1) if lit & 1 else (lit >> 1) + 1

        clauses = [tuple(map(dimacs, c)) for c in cnf.clauses] + [
            (dimacs(u),) for u in cnf.units]
        lines = [f"c {v + 1} {label} {formula.weights[v][1]:.10g}"
                 for v, label in enumerate(formula.labels)]
        lines += [f"c {name} " + ("false" if lits is None else " ".join(map(str, map(
            dimacs, lits))) or "true") for name, lits in cnf.roots.items()]
        lines.append(f"p cnf {cnf.var_count} {len(clauses)}")
        lines += [" ".join(map(str, c)) + " 0" for c in clauses]
        return "\n".join(lines) + "\n"

    def to_json(self) -> dict[str, Any]:
        names, program = self.names(), self.program
        return {
            "choices": [{"node": n, "name": names[n], "probability": c.probability,
                         "group": c.group} for n in self.nodes
                        if (c := program.choices.get(n)) is not None],
            "atoms": [{"node": n, "name": names[n], "bodies": [list(b) for b in
                                                                program.bodies[n]]}
                      for n in self.nodes if n in program.bodies],
            "queries": self.queries,
            "evidence": [{"name": o.name, "literal": o.literal, "value": o.value}
                         for o in self.evidence],
        }

    def to_networkx(self) -> Any:
        """The relevant AND-OR graph (see :meth:`GroundProgram.to_networkx`)."""
        return self.program.to_networkx(self.nodes, self.names())

    def formatted(self, form: str) -> str:
        if form == "json":
            return json.dumps(self.to_json(), indent=1) + "\n"
        return {"pl": self.to_pl, "dot": self.to_dot, "cnf": self.to_cnf}[form]()


def _rule_head(label: object) -> object | None:
    """The head ``h`` a probabilistic rule's choice label ``'$choice'(h)`` stands for,
    else None (labels are terms, which this layer reads without importing them)."""
    if getattr(label, "functor", None) != RULE_CHOICE:
        return None
    args: tuple[object, ...] = getattr(label, "args", ())
    return args[0]
