"""Soft-EM learning from (partial) interpretations, as ProbLog's ``lfi``.

Gutmann, Thon and De Raedt (ECML 2011).  The program is ground once for
every atom any example observes; examples are grouped by the set of atoms
they observe (one circuit per group, see :mod:`doorlog.lfi.groups`) and
identical examples are counted once with their multiplicity.  Each
iteration is one batched E-step per group and a closed-form M-step:

- a learnable fact or rule gets ``sum P(x, body | e) / sum P(body | e)``
  over its ground instances and the examples;
- the learnable heads of an annotated disjunction get their expected counts,
  normalised to the mass the fixed heads leave.

A parameter without support (its body true in no example) keeps its value
and is reported.  The log-likelihood is summed in log space; an example that
is impossible under the current parameters is an error naming it, or with
is left out and reported, as ProbLog does (an error naming it and the atom that
makes it impossible with ``strict``).  EM stops after
``max_iter`` iterations or when an iteration improves the log-likelihood by
less than ``min_improvement``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from doorlog.compilation.cache import CircuitCache
from doorlog.errors import DoorlogError, InconsistentEvidenceError, UnknownClause, UsageError
from doorlog.grounding.engine import Grounder
from doorlog.grounding.ground_program import CERTAIN
from doorlog.lfi.examples import (
    Example,
    Skipped,
    examples_from_mappings,
    impossible_example,
    read_examples,
)
from doorlog.lfi.groups import Counts, ExampleGroup
from doorlog.lfi.parameters import Disjunction, Parameter, Tunables, learnt_text, normalise
from doorlog.lfi.passes import BACKENDS, Mask
from doorlog.lfi.sources import ExampleSource, distinct_examples
from doorlog.program import Program
from doorlog.terms import Term

Progress = Callable[[int, float], None]


@dataclass
class LearnResult:
    """What a learning run found."""

    parameters: list[Parameter]
    log_likelihoods: list[float]
    """Log-likelihood of the examples before each M-step, then after the last one."""
    iterations: int
    program_text: str | None
    """The program with learnt values in place of ``t(...)`` (None for a program
    built without its text)."""
    unsupported: list[str] = field(default_factory=list)
    skipped: list[Skipped] = field(default_factory=list)
    """Examples left out as impossible (none with ``strict``: that is an error)."""
    compile_seconds: float = 0.0
    """Grounding and compiling the circuits, once."""
    iteration_seconds: list[float] = field(default_factory=list)
    """Wall time of each E-step (with its M-step)."""

    @property
    def weights(self) -> dict[str, float]:
        return {p.name: p.value for p in self.parameters}

    @property
    def log_likelihood(self) -> float:
        return self.log_likelihoods[-1]


def learn(program: Program | str | Path, examples: Iterable[Example | Mapping] | str | Path, *,
          max_iter: int = 1000, min_improvement: float = 1e-10, seed: int | None = 0,
          knowledge: str = "bdd", strict: bool = False, normalize: bool = True,
          stop: str = "likelihood",
          progress: Progress | None = None, prefer: str | None = None,
          cache: CircuitCache | None = None, client=None,
          backend: str = "auto") -> LearnResult:
    """Learn the ``t(...)`` parameters of ``program`` from ``examples`` by EM.

    ``program`` is a :class:`Program` or a path; ``examples`` a path to an
    evidence file, or a list of examples / mappings from atom to bool.
    ``prefer`` is a variable order that suited a similar program (see
    :mod:`doorlog.compilation.portfolio`), tried first.  The circuits are
    compiled through ``cache`` (by default the program's own, so learning
    again from other examples of the same shape compiles nothing).
    ``examples`` may also be an :class:`~doorlog.lfi.sources.ExampleSource`
    (read in chunks); with a ``dask.distributed`` ``client``, the E-step runs
    on its workers (:mod:`doorlog.lfi.distributed`).  ``backend`` is how the
    E-step is evaluated (:mod:`doorlog.lfi.passes`): ``"auto"`` by size,
    ``"plain"`` (Python) or ``"numpy"``; on a cluster always numpy.
    """
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 0:
        raise UsageError(f"max_iter must be a whole number of 0 or more, not {max_iter!r}")
    if not (0.0 <= min_improvement < math.inf or min_improvement == -math.inf):
        raise UsageError(f"min_improvement must be a finite number of 0 or more (or -inf: "
                         f"all max_iter iterations), not {min_improvement!r}")
    if backend not in BACKENDS:
        raise UsageError(f"backend must be one of {', '.join(BACKENDS)}, not {backend!r}")
    if stop not in STOPPING:
        raise UsageError(f"stop must be one of {', '.join(STOPPING)}, not {stop!r}")
    if not isinstance(program, Program):
        program = Program.from_file(program)
    examples = _as_examples(examples)
    if not examples:
        raise DoorlogError("No examples to learn from")
    tunables = Tunables(program.db, seed)
    parameters, disjunctions = tunables.parameters, tunables.disjunctions
    started = time.perf_counter()
    groups, skipped = _example_groups(program, examples, tunables, knowledge,
                                      strict, prefer,
                                      program.circuits if cache is None else cache,
                                      backend if client is None else "numpy")
    estep = _expectations if client is None else _dask_estep(client, groups, disjunctions)
    compile_seconds = time.perf_counter() - started
    trace: list[float] = []
    seconds: list[float] = []
    iterations = 0
    unsupported: set[str] = set()
    score, weights_settled = -math.inf, False
    while True:
        started = time.perf_counter()
        counts, groups, impossible = estep(groups, disjunctions, strict)
        skipped += impossible
        trace.append(counts.log_likelihood)
        if progress is not None:
            progress(iterations, counts.log_likelihood)
        converged = weights_settled if stop == "weights" else (
            len(trace) > 1 and trace[-1] - trace[-2] < min_improvement)
        if converged or iterations >= max_iter:
            break
        unsupported = _maximise(parameters, disjunctions, counts, normalize)
        iterations += 1
        score, previous = _weights_score(parameters, unsupported), score
        weights_settled = 0.0 <= score - previous <= min_improvement
        seconds.append(time.perf_counter() - started)
    learnt = sorted(parameters.values(), key=lambda p: p.clause.index)  # stable: as met
    text = None if program.text is None else learnt_text(program.text, learnt, program.name)
    return LearnResult(learnt, trace, iterations, text, sorted(unsupported), skipped,
                       compile_seconds, seconds)


STOPPING = ("likelihood", "weights")
"""When EM stops: the log-likelihood improves by less than ``min_improvement``, or
(ProbLog's rule) the sum of the logs of the learnt weights changes by 0 to
``min_improvement``."""


def _weights_score(parameters: Mapping[Hashable, Parameter], unsupported: set[str]) -> float:
    """ProbLog's convergence score: the sum of ln(weight) over the parameters the
    data supports, leaving out weights of 0."""
    return sum(math.log(p.value) for p in parameters.values()
               if p.value > 0.0 and p.name not in unsupported)


def _as_examples(examples) -> list[Example]:
    if isinstance(examples, ExampleSource):
        return distinct_examples(examples)
    if isinstance(examples, (str, Path)):
        return read_examples(examples)
    items = list(examples)
    if all(isinstance(e, Example) for e in items):
        return items
    return examples_from_mappings(items)


def _example_groups(program: Program, examples: list[Example], tunables: Tunables,
                    knowledge: str, strict: bool, prefer: str | None, cache: CircuitCache,
                    backend: str) -> tuple[list[ExampleGroup], list[Skipped]]:
    """Ground every observed atom once; group the examples by their observed atoms."""
    grounder = Grounder(program.db, learnable=tunables)
    literal: dict[Term, int | None] = {}
    text: dict[Term, str] = {}  # atoms are sorted by their text: write each once
    by_atoms: dict[tuple, dict[tuple, list[Example]]] = {}
    skipped: list[Skipped] = []
    for example in examples:
        values = _consistent_values(example)
        for atom in values:
            if atom not in literal:
                literal[atom] = _literal(grounder, atom, example)
                text[atom] = str(atom)
        kept = _uncertain(values, literal, example, strict)
        if isinstance(kept, Skipped):
            skipped.append(kept)
            continue
        atoms = tuple(sorted(kept, key=text.__getitem__))
        by_atoms.setdefault(atoms, {}).setdefault(tuple(kept[a] for a in atoms), []).append(
            example)
    grounder.program.check_groups()
    groups: list[ExampleGroup] = []
    for atoms, patterns in _merged(grounder, by_atoms, literal).items():
        rows = [tuple(-1 if v is None else int(v) for v in p) for p in patterns]
        names = [[e.name for e in same] for same in patterns.values()]
        multiplicity = [sum(e.weight for e in same) for same in patterns.values()]
        literals = tuple(literal[a] for a in atoms)
        prefer = groups[-1].circuit.order if groups else prefer  # groups are alike
        groups.append(ExampleGroup(grounder.program, literals, rows, multiplicity, names,
                                   tunables.parameters, knowledge, cache, prefer, atoms,
                                   backend))
    return groups, skipped


MERGE_GROWTH = 2.0
"""Merge all observed-atom sets into one circuit when it is at most this much bigger."""


def _merged(grounder: Grounder, by_atoms: dict[tuple, dict[tuple, list[Example]]],
            literal: dict) -> dict[tuple, dict[tuple, list[Example]]]:
    """One group over the union of the observed atoms, if that costs little.

    Examples that leave out some atoms (hidden variables) then share a single
    circuit, the atoms they do not observe weighted (1, 1), instead of one
    circuit and one batched pass per pattern of missing atoms.  Examples
    about unrelated parts of a large program keep their own, smaller, circuits.
    """
    if len(by_atoms) < 2:
        return by_atoms
    program = grounder.program
    sizes = [len(program.relevant_nodes([abs(literal[a]) for a in atoms]))
             for atoms in by_atoms]
    union = tuple(sorted({a for atoms in by_atoms for a in atoms}, key=str))
    if len(program.relevant_nodes([abs(literal[a]) for a in union])) > MERGE_GROWTH * max(sizes):
        return by_atoms
    merged: dict[tuple, list[Example]] = {}
    for atoms, patterns in by_atoms.items():
        for values, same in patterns.items():
            known = dict(zip(atoms, values, strict=True))
            merged.setdefault(tuple(known.get(a) for a in union), []).extend(same)
    return {union: merged}


def _literal(grounder: Grounder, atom: Term, example: Example) -> int | None:
    """The literal of an observed atom; an atom without clauses is an error at the
    line of the examples file that observes it."""
    try:
        grounder.check_defined(atom)
    except UnknownClause as error:
        raise UnknownClause(f"{error.base_message} (observed atom {atom})",
                            example.location_of(atom) or error.location) from None
    return grounder.literal(atom)


def _consistent_values(example: Example) -> dict[Term, bool]:
    values: dict[Term, bool] = {}
    for atom, value in example.observations:
        if values.setdefault(atom, value) != value:
            raise InconsistentEvidenceError(
                f"Example {example.name} observes {atom} both true and false")
    return values


def _uncertain(values: dict[Term, bool], literal: dict, example: Example,
               strict: bool) -> dict[Term, bool] | Skipped:
    """The observations that are not certain, one per ground node, or why the
    example is impossible if one contradicts the program or another observation
    of the same node (``a :- d.``: ``a`` is ``d``); an error if ``strict``."""
    kept = {}
    node: dict[int, tuple[Term, bool]] = {}
    for atom, value in values.items():
        lit = literal[atom]
        if lit is None or lit == CERTAIN:
            if value != (lit == CERTAIN):
                return impossible_example(example.name, f"{atom} is "
                                   f"{'always' if lit == CERTAIN else 'never'} true but "
                                   f"observed {'true' if value else 'false'}", strict)
            continue
        same = node.setdefault(abs(lit), (atom, value == (lit > 0)))
        if same[1] != (value == (lit > 0)):
            return impossible_example(example.name, f"{_literal_text(atom, value)} contradicts "
                               f"{_literal_text(same[0], values[same[0]])}: the program makes "
                               f"them {'the same' if literal[same[0]] == lit else 'opposite'}"
                               " atoms", strict)
        if same[0] == atom:
            kept[atom] = value
    return kept


def _literal_text(atom: Term, value: bool) -> str:
    return str(atom) if value else f"\\+{atom}"


def _expectations(groups: list[ExampleGroup], disjunctions: Mapping[Hashable, Disjunction],
                  strict: bool) -> tuple[Counts, list[ExampleGroup], list[Skipped]]:
    """One E-step: the counts, the groups left, and the examples found impossible.

    An example impossible under the current parameters leaves its group and
    the E-step starts again without it (an error if ``strict``).
    """
    skipped: list[Skipped] = []
    while True:
        counts = Counts()
        found = _first_impossible(groups, counts, disjunctions)
        if found is None:
            return counts, groups, skipped
        position, impossible = found
        group = groups[position]
        skipped += [impossible_example(name, why, strict)
                    for name, why in group.impossible_reasons(impossible)]
        rest = group.without(impossible)
        groups = groups[:position] + ([rest] if rest is not None else []) + groups[position + 1:]


def _dask_estep(client, groups: list[ExampleGroup],
                disjunctions: Mapping[Hashable, Disjunction]):
    from doorlog.lfi.distributed import DaskEStep

    return DaskEStep(client, groups, disjunctions)


def _first_impossible(groups: list[ExampleGroup], counts: Counts,
                      disjunctions: Mapping[Hashable, Disjunction]
                      ) -> tuple[int, Mask] | None:
    """Add each group's counts to ``counts`` up to the first group with impossible
    rows: then (its position, the rows)."""
    for position, group in enumerate(groups):
        impossible = group.expectations(counts, disjunctions)
        if impossible is not None:
            return position, impossible
    return None


NO_SUPPORT = 1e-9
"""Expected support (in examples) below which a parameter counts as unsupported.

A body that holds in no example comes out of the log-space E-step as ~1e-15,
not 0, and its heads' counts as noise of the same size; normalised, that
noise looked like a real estimate (a head at 1.0 that no example reaches).
Counts this small carry no information anyway: ``P(x | e) - p (1 - P(B | e))``
loses ~1e-16 to cancellation, a relative error of 1e-7 at this support.
"""


def _maximise(parameters: dict[Hashable, Parameter], disjunctions: Mapping[Hashable, Disjunction],
              counts: Counts, normalize: bool = True) -> set[str]:
    """Closed-form M-step; returns the names of parameters without support.

    Without ``normalize`` (ProbLog's ``--nonormalize``) a disjunction's heads are
    each their count over the support, not scaled to the mass the fixed heads leave.
    """
    unsupported = set()
    for index, parameter in parameters.items():
        if parameter.disjunction is None:
            support = counts.support.get(index, 0.0)
            if support > NO_SUPPORT:
                parameter.value = min(1.0, max(0.0, counts.hits[index] / support))
            else:
                unsupported.add(parameter.name)
    for disjunction in disjunctions.values():
        learnable = [parameters[k] for k in disjunction.parameter_keys() if k in parameters]
        hits = [counts.hits.get(p.key, 0.0) for p in learnable]
        support = max((counts.support.get(k, 0.0) for k in disjunction.parameter_keys()),
                      default=0.0)
        if support > NO_SUPPORT and sum(hits) > 0.0:
            for p, h in zip(learnable, hits, strict=True):
                p.value = h if normalize else min(1.0, h / support)
            if normalize:
                normalise(parameters, disjunction)
        else:
            unsupported.update(p.name for p in learnable)
    return unsupported
