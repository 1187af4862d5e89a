"""The two remedies that keep every door answerable; both are counted, never silent.

- **Laplace smoothing** (:func:`smooth`).  Maximum likelihood gives a feature
  value that no training door of an action showed probability 0, so one
  unseen value would make a test door impossible.  After EM every learnt
  annotated disjunction with ``K`` learnable heads, learnt values ``p_k`` and
  support ``n`` (the expected number of training doors in which its body
  holds, EM's own denominator) becomes ``(n p_k + a) / (n + K a)`` with
  pseudo-count ``a = PSEUDO_COUNT = 1``; a single learnable fact or rule is a
  two-headed case.  A CPT whose body no training door reached (``n = 0``)
  becomes uniform.  A theory's ``pseudo_count(Head, Body, N)`` facts add N
  imaginary doors to one head (its soft rules).
- **Unobserving contradicted features** (:func:`make_possible`).  Smoothing
  cannot reopen what a hard rule closes (a ``square`` handle under
  ``action(down)`` in the paper's theory is not a head at all), so a door
  whose evidence still has probability 0 -- a test door under the learnt
  model, or a training door under the theory with its labels -- is given the
  smallest set of features to leave unobserved that makes it possible; of
  several such sets of that size, the first in the order of ``FEATURES``.  The
  reasoning is the detector's: a box measurement that the background
  knowledge rules out is taken to be a misreading, and is marginalised out
  rather than believed.  Labels are never dropped.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import replace

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.door.features import FEATURES
from doorlog.errors import DoorlogError
from doorlog.lfi.parameters import Disjunction, Parameter
from doorlog.program import Program

PSEUDO_COUNT = 1.0
"""Laplace's add-one: every head of a learnt CPT counts one imaginary door."""


class ImpossibleDoor(DoorlogError):
    """A door the theory rules out even with no feature observed (its labels contradict it)."""


def make_possible(batch: BatchQuery, rows: Sequence[Mapping[str, bool | None]],
                  describe: Callable[[int], str] = lambda i: f"rows[{i}]",
                  ) -> tuple[list[dict[str, bool | None]], list[tuple[str, ...]], np.ndarray]:
    """Each row, with the fewest features unobserved (set to None) that give it a
    probability above 0.  Returns (rows, features dropped per row, the batch's
    probabilities for the returned rows).  ``describe(i)`` names row i in errors.

    Sets are tried by size, one batch per size for the rows still impossible:
    most rows need one feature dropped, so the larger sets are rarely evaluated.
    """
    rows = [dict(row) for row in rows]
    dropped: list[tuple[str, ...]] = [() for _ in rows]
    answers = batch.probabilities(rows)
    impossible = [i for i, p in enumerate(answers) if np.isnan(p).any()]
    for size in range(1, len(FEATURES) + 1):
        if not impossible:
            return rows, dropped, answers
        choices = list(itertools.combinations(FEATURES, size))
        variants = [_unobserve(rows[i], c) for i in impossible for c in choices]
        variant_answers = batch.probabilities(variants)
        possible = ~np.isnan(variant_answers).any(axis=1).reshape(len(impossible), -1)
        for k, i in enumerate(impossible):
            if possible[k].any():
                first = int(np.argmax(possible[k]))
                rows[i], dropped[i] = variants[k * len(choices) + first], choices[first]
                answers[i] = variant_answers[k * len(choices) + first]
        impossible = [i for k, i in enumerate(impossible) if not possible[k].any()]
    if impossible:
        raise ImpossibleDoor(f"{describe(impossible[0])} is impossible under the theory even "
                             "with no feature observed (its labels contradict it)")
    return rows, dropped, answers


def _unobserve(row: Mapping[str, bool], features: Iterable[str]) -> dict[str, bool | None]:
    names = set(features)
    return {atom: (None if atom.split("(", 1)[0] in names else value)
            for atom, value in row.items()}


def repair_training(batch: BatchQuery, examples: list[dict[str, bool]],
                    describe: Callable[[int], str],
                    ) -> tuple[list[dict[str, bool]], list[tuple[str, ...]]]:
    """Leave out the features that make a training door impossible under the
    theory (``batch`` has EM's start values, so only hard rules can close a
    door).  EM never makes a possible door impossible, so this check, before
    EM runs, finds every door that EM would have to leave out.  Returns the
    examples (unobserved atoms removed) and the features dropped per example."""
    fixed, dropped, _ = make_possible(batch, examples, describe)
    kept = [{atom: value for atom, value in row.items() if value is not None}
            for row in fixed]
    return kept, dropped


def soft_rule_counts(program: Program) -> dict[tuple[str, str], float]:
    """The theory's ``pseudo_count(Head, Body, N)`` facts: N extra imaginary
    doors for ``Head`` in the CPT whose body is ``Body`` (a soft rule)."""
    counts = {}
    for clause in program.db.clauses:
        head = clause.head
        if getattr(head, "functor", None) == "pseudo_count" and len(head.args) == 3:
            atom, body, number = head.args
            try:
                counts[(str(atom), str(body))] = float(str(number))
            except ValueError:
                raise DoorlogError(f"pseudo_count/3 needs a number, not {number}",
                                   clause.location) from None
    return counts


def smooth(parameters: list[Parameter], disjunctions: Mapping[int, Disjunction],
           support: Mapping[int, float], pseudo_count: float,
           soft_rules: Mapping[tuple[str, str], float] | None = None) -> list[Parameter]:
    """Smoothed copies of learnt parameters: each head's expected count plus
    ``pseudo_count`` plus its soft-rule pseudo-count, normalised (the posterior
    mean under a Dirichlet prior; see the module docstring)."""
    extra = soft_rules or {}

    def prior(p: Parameter) -> float:
        return pseudo_count + extra.get((str(p.clause.head), str(p.clause.body)), 0.0)

    by_index = {p.clause.index: p for p in parameters}
    result = {}
    for p in parameters:
        if p.disjunction is None:
            n = support.get(p.clause.index, 0.0)
            total = n + prior(p) + pseudo_count
            result[p.clause.index] = (n * p.value + prior(p)) / total if total else p.value
    for disjunction in disjunctions.values():
        heads = [by_index[c.index] for c in disjunction.heads if c.index in by_index]
        room = max(0.0, 1.0 - disjunction.fixed_mass)
        n = support.get(heads[0].clause.index, 0.0)
        learnt = sum(p.value for p in heads)
        total = n + sum(prior(p) for p in heads)
        for p in heads:
            share = p.value / learnt if learnt > 0 else 1 / len(heads)
            result[p.clause.index] = room * ((n * share + prior(p)) / total
                                             if total else share)
    return [replace(p, value=result[p.clause.index]) for p in parameters]
