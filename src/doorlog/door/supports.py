"""The door theories' atoms, and the training doors' supports (what smoothing
needs from a learnt theory).

Every piece of door code writes a label or feature atom through ``atom_text``
and one-hot evidence through ``one_hot``, so the atoms the evidence names and
the atoms the batches query cannot drift apart."""

from __future__ import annotations

import copy
from collections.abc import Iterable

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.door.data import ACTION_POINTS, ACTIONS, CLASSES, Door, UnknownLabel
from doorlog.door.features import FEATURE_VALUES, Thresholds, discretise
from doorlog.lfi.parameters import Parameter
from doorlog.program import Program


def atom_text(name: str, value: str) -> str:
    """The ground atom ``name(value)`` as ProbLog writes it (values are plain atoms)."""
    return f"{name}({value})"


def one_hot(name: str, values: Iterable[str], chosen: str | None) -> dict[str, bool]:
    """Evidence that ``name`` takes the value ``chosen`` and none of its other
    ``values`` (all false when ``chosen`` is None or not among them)."""
    return {atom_text(name, value): value == chosen for value in values}


FEATURE_ATOMS = tuple(atom_text(name, value) for name, values in FEATURE_VALUES.items()
                      for value in values)
ACTION_ATOMS = tuple(atom_text("action", a) for a in ACTIONS)
POINT_ATOMS = tuple(atom_text("action_point", p) for p in ACTION_POINTS)


def evidence_atoms(door: Door, thresholds: Thresholds | None = None,
                   with_labels: bool = False) -> list[tuple[str, bool]]:
    """ProbLog evidence for one door: each feature's observed value true and its
    other values false; with labels, the same for ``action`` and ``action_point``
    (so a learner sees the classes as mutually exclusive, as the paper's ADs are)."""
    atoms = [item for name, value in discretise(door, thresholds).items()
             for item in one_hot(name, FEATURE_VALUES[name], value).items()]
    if with_labels:
        labels = {"action": door.action, "action_point": door.action_point}
        for name, value in labels.items():
            if value is None:
                raise UnknownLabel("the door has no label, so it cannot give evidence "
                                   "with labels", f"door {door.id}, column {name}", None, name)
            atoms += one_hot(name, CLASSES[name], value).items()
    return atoms


class LearntCounts:
    """The theory's supports query, compiled once: at some parameter values it
    gives the supports of the learnt clauses and tells which doors it finds
    impossible.

    A clause's support is the expected number of training doors in which its
    body holds (an auxiliary atom per distinct body is queried).  Bodies are
    taken as written: exact for ground clauses, as all door theories are.
    """

    def __init__(self, source: str, parameters: list[Parameter], knowledge: str):
        bodies: dict[str, list[int]] = {}
        for p in parameters:
            bodies.setdefault(str(p.clause.body), []).append(p.clause.index)
        self._always = [i for i in bodies.pop("true", [])]
        self._rules = [(f"'$doorlog_support'({n})", body, indices)
                       for n, (body, indices) in enumerate(bodies.items())]
        program = Program.from_string(
            source + "\n" + "".join(f"{head} :- {body}.\n" for head, body, _ in self._rules))
        queries = [ACTION_ATOMS[0]] + [head for head, _, _ in self._rules]
        self.batch = BatchQuery(program, queries, FEATURE_ATOMS + ACTION_ATOMS + POINT_ATOMS,
                                knowledge, learnable=parameter_values(parameters))

    def with_parameters(self, parameters: list[Parameter]) -> LearntCounts:
        counts = copy.copy(self)
        counts.batch = self.batch.with_parameters(parameter_values(parameters))
        return counts

    def supports(self, examples: list[dict[str, bool]],
                 counts: np.ndarray) -> dict[int, float]:
        """By clause index; ``counts[i]`` doors are like ``examples[i]``."""
        support = dict.fromkeys(self._always, float(counts.sum()))
        totals = np.nansum(self.batch.probabilities(examples) * counts[:, None], axis=0)[1:]
        for (_, _, indices), total in zip(self._rules, totals, strict=True):
            support.update(dict.fromkeys(indices, float(total)))
        return support

    def impossible(self, rows: list[dict[str, bool]]) -> list[bool]:
        if not rows:
            return []
        return [bool(flag) for flag in np.isnan(self.batch.probabilities(rows)).any(axis=1)]




def parameter_values(parameters: Iterable[Parameter]) -> dict[int, float]:
    return {p.clause.index: p.value for p in parameters}
