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
from collections.abc import Callable, Iterator, Sequence
from functools import cached_property
from random import Random
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, TypeVar

from doorlog.errors import DoorlogError, InvalidArgument
from doorlog.kc.formula import Formula
from doorlog.kc.nnf import NNF, unknown_root
from doorlog.kc.semiring import Semiring, literal_values

if TYPE_CHECKING:  # numpy is imported on first batched use: see ``Circuit.flat``
    import numpy as np
    from numpy.typing import ArrayLike

    from doorlog.kc.flat import FlatCircuit

Weights = Sequence[tuple[float, float]]
T = TypeVar("T")

OnLimit = Callable[[int], "int | None"]
"""Called with its node limit when a compilation reaches it: returns a higher
limit (None: none) and the compilation goes on where it was, or raises (for
example to stop it because something else answered first)."""


class CircuitSize(NamedTuple):
    """Nodes and edges of a circuit (shared parts counted once)."""

    nodes: int
    edges: int


class NodeLimitExceeded(Exception):
    """A compilation grew past its node limit; the caller may retry another way."""


class Circuit(ABC):
    """A compiled formula: weighted model counts of its named roots.

    A subclass compiles in ``__init__(formula, node_limit, on_limit)`` and,
    once it holds more than ``node_limit`` nodes, asks ``on_limit`` for a
    higher limit, or raises :class:`NodeLimitExceeded` without one.
    """

    order_sensitive: ClassVar[bool] = False
    """Whether the circuit's size depends on the formula's variable order
    enough that trying several orders under node budgets pays (see
    :mod:`doorlog.compilation.portfolio`)."""

    quick_budget: ClassVar[int] = 5_000
    """How far (in its node limit's units) a compilation goes before another
    compiler gets its first turn (see :mod:`doorlog.compilation.portfolio`):
    about half a second's work of the d-DNNF search, and above what the
    formulas it finds easy take."""

    def __init__(self, formula: Formula, node_limit: int | None = None,
                 on_limit: OnLimit | None = None):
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

    def to_networkx(self) -> Any:
        """The roots as smooth d-DNNF in a ``networkx.DiGraph`` (see :meth:`NNF.to_networkx`)."""
        nnf, roots = self.to_nnf()
        return nnf.to_networkx(roots, [str(label) for label in self.formula.labels])

    @cached_property
    def flat(self) -> FlatCircuit:
        """The circuit frozen into numpy arrays (built once, on first use).

        numpy is imported here, not at the top: a plain ``doorlog query`` never
        needs it, and importing it would double the command's start-up time.
        """
        from doorlog.kc.flat import FlatCircuit

        nnf, roots = self.to_nnf()
        return FlatCircuit.from_nnf(nnf, roots, self.formula.variable_count)

    def checked_weights(self, weights: Weights | None) -> Weights:
        """``weights`` (the formula's own if None), one (false, true) pair per variable."""
        if weights is None:
            return self.formula.weights
        if len(weights) != self.formula.variable_count:
            raise InvalidArgument(f"Weights for {len(weights)} variables; the formula has "
                                  f"{self.formula.variable_count}")
        return weights

    def evaluate(self, semiring: Semiring[T], weights: Weights | None = None,
                 roots: Sequence[str] | None = None) -> dict[str, T]:
        """The value of each root (all by default) in ``semiring``, literals valued from
        ``weights`` (the formula's own by default).

        Every doorlog circuit is smooth and deterministic over exactly the
        formula's variables, so any semiring is exact here.  This default
        walks the smooth d-DNNF (:meth:`NNF.evaluate`); a circuit with a
        faster native pass overrides it.
        """
        nnf, nodes = self.to_nnf()
        names = self.roots if roots is None else list(roots)
        for name in names:
            if name not in nodes:
                raise unknown_root(name, nodes)
        neg, pos = literal_values(semiring, self.checked_weights(weights))
        return nnf.evaluate({name: nodes[name] for name in names}, semiring, neg, pos)

    def mpe(self, root: str, weights: Weights | None = None) -> tuple[float, list[bool]]:
        """(ln weight, value of every variable) of the root's most probable model.

        ``-inf`` (and some assignment) if the root has no model.  Ties between
        equally probable models are broken the same way on every run, by the
        circuit's structure.
        """
        import numpy as np

        w = np.asarray(self.checked_weights(weights), dtype=float).reshape(-1, 2)
        best, models = self.flat.mpe(w[None, :, 1], w[None, :, 0], root)
        return float(best[0]), [bool(v) for v in models[0]]

    def sample(self, root: str, count: int, rng: Random,
               weights: Weights | None = None) -> list[list[bool]]:
        """``count`` exact samples of the root's models (values of every variable),
        each drawn with probability its weight / the root's weighted count."""
        import numpy as np

        w = np.asarray(self.checked_weights(weights), dtype=float).reshape(-1, 2)
        generator = np.random.default_rng(rng.getrandbits(64))
        models = self.flat.sample(count, generator, w[None, :, 1], w[None, :, 0], root)
        return [[bool(v) for v in row] for row in models]

    def terms(self, root: str, weights: Weights | None = None
              ) -> Iterator[tuple[float, list[tuple[int, bool]]]]:
        """Disjoint terms whose disjunction is the root, heaviest first: (ln mass,
        [(variable, value), ...]); a term's mass sums out the variables it omits.

        Only a decision diagram has them as its paths; other circuits refuse.
        """
        raise InvalidArgument(f"{type(self).__name__} has no disjoint terms; compile "
                              "with the bdd compiler")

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
            node_limit: int | None = None, on_limit: OnLimit | None = None) -> Circuit:
    """Compile ``formula`` with the named compiler (``bdd`` or ``ddnnf``).

    With ``node_limit`` a compilation that grows past that many nodes raises
    :class:`NodeLimitExceeded` (so that the caller can retry another way),
    unless ``on_limit`` lets it go on.
    """
    return compiler(knowledge)(formula, node_limit, on_limit)
