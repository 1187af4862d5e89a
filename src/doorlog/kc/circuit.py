"""The one interface every knowledge compiler implements.

``compile(formula, knowledge)`` turns a ``Formula`` into a ``Circuit``: a
structure over the formula's variables with one compiled node per named root
(each conjoined with the formula's exactly-one constraints).  A circuit
answers weighted model counts for any weights, so one compilation serves many
evaluations (conditional queries, learning iterations).
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from collections.abc import Sequence
from functools import cached_property
from typing import TYPE_CHECKING, ClassVar, NamedTuple

from doorlog.errors import DoorlogError
from doorlog.kc.formula import Formula
from doorlog.kc.nnf import NNF

if TYPE_CHECKING:  # numpy is imported on first batched use: see ``Circuit.flat``
    import numpy as np
    from numpy.typing import ArrayLike

    from doorlog.kc.flat import FlatCircuit

Weights = Sequence[tuple[float, float]]


class CircuitSize(NamedTuple):
    """Nodes and edges of a circuit (shared parts counted once)."""

    nodes: int
    edges: int


class NodeLimitExceeded(Exception):
    """A compilation grew past its node limit; the caller may retry another way."""


class Circuit(ABC):
    """A compiled formula: weighted model counts of its named roots.

    A subclass compiles in ``__init__(formula, node_limit)`` and raises
    :class:`NodeLimitExceeded` once it holds more than ``node_limit`` nodes.
    """

    order_sensitive: ClassVar[bool] = False
    """Whether the circuit's size depends on the formula's variable order
    enough that trying several orders under node budgets pays (see
    :mod:`doorlog.compilation.portfolio`)."""

    def __init__(self, formula: Formula, node_limit: int | None = None):
        self.formula = formula

    @property
    def order(self) -> str | None:
        """The variable order it was compiled in (its formula's)."""
        return self.formula.order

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

    @abstractmethod
    def to_nnf(self) -> tuple[NNF, dict[str, int]]:
        """The roots as smooth d-DNNF over exactly the formula's variables."""

    @cached_property
    def flat(self) -> FlatCircuit:
        """The circuit frozen into numpy arrays (built once, on first use).

        numpy is imported here, not at the top: a plain ``doorlog query`` never
        needs it, and importing it would double the command's start-up time.
        """
        nnf, roots = self.to_nnf()
        return nnf.flatten(roots, self.formula.variable_count)

    def wmc_batch(self, w_true: ArrayLike, w_false: ArrayLike | None = None,
                  root: str | None = None, log: bool = False) -> np.ndarray:
        """One root's count for each row of weights; see :meth:`FlatCircuit.wmc_batch`."""
        return self.flat.wmc_batch(w_true, w_false, root, log)

    def marginals_batch(self, w_true: ArrayLike, w_false: ArrayLike | None = None,
                        root: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ln count, P(variable | root)) per row; see :meth:`FlatCircuit.marginals_batch`."""
        return self.flat.marginals_batch(w_true, w_false, root)


COMPILERS = {"bdd": ("doorlog.kc.bdd_compiler", "BDDCircuit"),
             "ddnnf": ("doorlog.kc.ddnnf", "DDNNFCircuit")}
"""``--knowledge`` name -> (module, class) of its circuit, imported on first use:
a plain query with the default compiler never loads the other one."""


def compilers() -> list[str]:
    """The names of the knowledge compilers."""
    return sorted(COMPILERS)


def compiler(knowledge: str) -> type[Circuit]:
    """The circuit class of a knowledge compiler, by name."""
    if knowledge not in COMPILERS:
        raise DoorlogError(f"Unknown knowledge compiler {knowledge!r}; "
                           f"choose from {', '.join(compilers())}")
    module, name = COMPILERS[knowledge]
    cls: type[Circuit] = getattr(importlib.import_module(module), name)
    return cls


def compile(formula: Formula, knowledge: str = "bdd",  # noqa: A001
            node_limit: int | None = None) -> Circuit:
    """Compile ``formula`` with the named compiler (``bdd`` or ``ddnnf``).

    With ``node_limit`` a compilation that grows past that many nodes raises
    :class:`NodeLimitExceeded`, so that the caller can retry another way.
    """
    return compiler(knowledge)(formula, node_limit)
