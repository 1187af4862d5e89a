"""Negation normal form circuits: one representation every compiler flattens to.

:class:`NNF` builds a hash-consed DAG of literal, AND and OR nodes; node ids
are ints in creation order, so children always have smaller ids than their
parents.  :meth:`doorlog.kc.flat.FlatCircuit.from_nnf` freezes the part
below some named roots into numpy arrays that evaluate a whole batch of
weight vectors at once.  The BDD compiler converts its decision
nodes to NNF; the d-DNNF compiler builds NNF directly.

The empty AND is true and the empty OR is false.  ``conjoin`` and
``disjoin`` only simplify what keeps every property of the circuit: constants
are absorbed, single children are returned, children are deduplicated.

>>> nnf = NNF()
>>> x, y = nnf.literal(0, True), nnf.literal(1, False)
>>> f = nnf.disjoin([nnf.conjoin([x, y]), nnf.literal(0, False)])
>>> nnf.conjoin([x, nnf.true]) == x, nnf.disjoin([x, nnf.true]) == nnf.true
(True, True)
>>> nnf.below([f]) == sorted({x, y, nnf.literal(0, False), nnf.conjoin([x, y]), f})
True
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

from doorlog.errors import InvalidArgument
from doorlog.kc.bdd.walk import dot_escape

if TYPE_CHECKING:
    from doorlog.kc.semiring import Semiring

T = TypeVar("T")

LIT_TRUE, LIT_FALSE, AND, OR = 0, 1, 2, 3
"""Node kinds: a positive literal, a negative literal, a conjunction, a disjunction."""


class NNF:
    """A hash-consed NNF DAG (see the module docstring)."""

    def __init__(self) -> None:
        self.kinds: list[int] = []
        self.vars: list[int] = []
        """The variable of a literal node; -1 for gates."""
        self.children: list[tuple[int, ...]] = []
        self._unique: dict[tuple[int, int, tuple[int, ...]], int] = {}
        self.false = self._node(OR, -1, ())
        self.true = self._node(AND, -1, ())

    def _node(self, kind: int, var: int, children: tuple[int, ...]) -> int:
        key = (kind, var, children)
        node = self._unique.get(key)
        if node is None:
            node = self._unique[key] = len(self.kinds)
            self.kinds.append(kind)
            self.vars.append(var)
            self.children.append(children)
        return node

    def __len__(self) -> int:
        return len(self.kinds)

    def literal(self, var: int, positive: bool) -> int:
        return self._node(LIT_TRUE if positive else LIT_FALSE, var, ())

    def conjoin(self, nodes: Iterable[int]) -> int:
        return self._gate(AND, nodes, absorbing=self.false, unit=self.true)

    def disjoin(self, nodes: Iterable[int]) -> int:
        return self._gate(OR, nodes, absorbing=self.true, unit=self.false)

    def _gate(self, kind: int, nodes: Iterable[int], absorbing: int, unit: int) -> int:
        kept = []
        for node in dict.fromkeys(nodes):
            if node == absorbing:
                return absorbing
            if node != unit:
                kept.append(node)
        if len(kept) == 1:
            return kept[0]
        return self._node(kind, -1, tuple(sorted(kept))) if kept else unit

    def below(self, roots: Iterable[int]) -> list[int]:
        """Every node reachable from ``roots``, in increasing (topological) order."""
        seen = set()
        stack = list(roots)
        while stack:
            node = stack.pop()
            if node not in seen:
                seen.add(node)
                stack.extend(self.children[node])
        return sorted(seen)

    def edge_count(self, roots: Iterable[int]) -> int:
        return sum(len(self.children[n]) for n in self.below(roots))

    def evaluate(self, roots: Mapping[str, int], semiring: Semiring[T],
                 neg: Sequence[T], pos: Sequence[T]) -> dict[str, T]:
        """The value of each root in ``semiring``, ``neg[v]``/``pos[v]`` the literals' values.

        One pass over the nodes below the roots in id order (children first):
        an AND is ``times`` of its children, an OR ``plus``, the empty AND
        ``one`` and the empty OR ``zero``.
        """
        values: dict[int, T] = {}
        plus, times = semiring.plus, semiring.times
        for node in self.below(roots.values()):
            kind = self.kinds[node]
            if kind == LIT_TRUE:
                values[node] = pos[self.vars[node]]
            elif kind == LIT_FALSE:
                values[node] = neg[self.vars[node]]
            else:
                combine = times if kind == AND else plus
                value = semiring.one if kind == AND else semiring.zero
                for child in self.children[node]:
                    value = combine(value, values[child])
                values[node] = value
        return {name: values[node] for name, node in roots.items()}

    def to_networkx(self, roots: Mapping[str, int], labels: Sequence[str]) -> Any:
        """The nodes below ``roots`` as a ``networkx.DiGraph`` (edges parent -> child).

        A node has ``kind`` (``"literal"``, ``"and"`` or ``"or"``); a literal
        also ``variable``, ``positive`` and ``label`` (``labels[variable]``); a
        root has ``roots``, the names it answers.  networkx is imported here only.
        """
        import networkx as nx  # type: ignore[import-untyped]

        graph = nx.DiGraph()
        names: dict[int, list[str]] = {}
        for name, node in roots.items():
            names.setdefault(node, []).append(name)
        kinds = {LIT_TRUE: "literal", LIT_FALSE: "literal", AND: "and", OR: "or"}
        for node in self.below(roots.values()):
            kind = self.kinds[node]
            attributes: dict[str, object] = {"kind": kinds[kind]}
            if kind in (LIT_TRUE, LIT_FALSE):
                var = self.vars[node]
                attributes |= {"variable": var, "positive": kind == LIT_TRUE,
                               "label": labels[var]}
            if node in names:
                attributes["roots"] = names[node]
            graph.add_node(node, **attributes)
            graph.add_edges_from((node, child) for child in self.children[node])
        return graph

    def to_dot(self, roots: Mapping[str, int], names: list[str]) -> str:
        """Graphviz text: gates as ∧/∨, literals by variable name."""
        lines = ["digraph nnf {"]
        for node in self.below(roots.values()):
            kind = self.kinds[node]
            if kind <= LIT_FALSE:
                name = names[self.vars[node]] if self.vars[node] < len(names) \
                    else f"x{self.vars[node]}"
                label = name if kind == LIT_TRUE else f"¬{name}"
            else:
                label = ("∧" if kind == AND else "∨") if self.children[node] else (
                    "⊤" if kind == AND else "⊥")
            lines.append(f'  n{node} [label="{dot_escape(label)}"];')
            lines.extend(f"  n{node} -> n{child};" for child in self.children[node])
        for name, node in roots.items():
            lines.append(f'  "{dot_escape(name)}" [shape=box];')
            lines.append(f'  "{dot_escape(name)}" -> n{node};')
        lines.append("}")
        return "\n".join(lines) + "\n"


def unknown_root(root: str, roots: Iterable[str]) -> InvalidArgument:
    """The error for a root name that a circuit does not have."""
    return InvalidArgument(f"No root named {root!r}; this circuit has {sorted(roots)}")
