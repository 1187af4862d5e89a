"""The one interface every knowledge compiler implements.

``compile(formula, knowledge)`` turns a ``Formula`` into a ``Circuit``: a
structure over the formula's variables with one compiled node per named root
(each conjoined with the formula's exactly-one constraints).  A circuit
answers weighted model counts for any weights, so one compilation serves many
evaluations (conditional queries, learning iterations).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

from doorlog.errors import DoorlogError
from doorlog.kc.formula import Formula

Weights = Sequence[tuple[float, float]]


@dataclass(frozen=True)
class CircuitSize:
    nodes: int
    edges: int


class Circuit(ABC):
    """A compiled formula: weighted model counts of its named roots."""

    def __init__(self, formula: Formula):
        self.formula = formula

    @property
    def roots(self) -> list[str]:
        return list(self.formula.roots)

    @abstractmethod
    def wmc(self, root: str, weights: Weights | None = None) -> float:
        """Weighted model count of a root; the formula's own weights by default."""

    @abstractmethod
    def size(self) -> CircuitSize:
        """Nodes and edges of the whole circuit (shared parts counted once)."""

    @abstractmethod
    def to_dot(self) -> str:
        """The circuit as Graphviz text, roots labelled by name."""


COMPILERS: dict[str, type[Circuit]] = {}


def register(name: str):
    """Class decorator adding a compiler under a ``--knowledge`` name."""

    def decorate(cls: type[Circuit]) -> type[Circuit]:
        COMPILERS[name] = cls
        return cls

    return decorate


def compile(formula: Formula, knowledge: str = "bdd",  # noqa: A001
            node_limit: int | None = None) -> Circuit:
    """Compile ``formula`` with the named compiler (``bdd``).

    With ``node_limit`` a compilation that grows past that many nodes raises
    ``NodeLimitExceeded``, so that the caller can retry with another order.
    """
    from doorlog.kc import bdd_compiler  # noqa: F401  (registers itself)

    try:
        compiler = COMPILERS[knowledge]
    except KeyError:
        raise DoorlogError(f"Unknown knowledge compiler {knowledge!r}; "
                         f"choose from {', '.join(sorted(COMPILERS))}") from None
    return compiler(formula, node_limit)
