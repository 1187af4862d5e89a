"""The training doors as ``DoorModel.fit`` learns from them: distinct rows, counted.

A door reaches the learner only as its row of discrete codes (five features,
two labels), so ``fit`` needs the distinct rows, each row's count and where
it was first met -- not the doors.  :class:`DistinctRows` counts them chunk
by chunk, so a doors CSV read in chunks (:func:`streamed_rows`) costs memory
for one chunk and the rows (at most 405 x 40), however long the file.  The
doors themselves are read again only to name the ones the theory made the
learner repair (:meth:`TrainingRows.repaired`).

Training under detector noise is the exception: its EM reweights every
door's feature combinations each round, so a table with noise keeps its
doors (:func:`table_rows`), and a stream with noise is read whole.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from doorlog.door.counting import distinct_rows, label_codes
from doorlog.door.data import ACTION_POINTS, ACTIONS, DoorTable, read_table
from doorlog.door.features import Thresholds, feature_codes
from doorlog.door.noise import NoiseModel, door_sigmas, feature_distribution
from doorlog.door.soft import expected_rows
from doorlog.door.supports import ACTION_ATOMS, FEATURE_ATOMS, POINT_ATOMS
from doorlog.lfi.examples import Example
from doorlog.parser import parse_term

if TYPE_CHECKING:
    from doorlog.door.sources import DoorCsvSource


@dataclass
class DistinctRows:
    """Distinct code rows in order of first appearance, each with its (possibly
    fractional) count and where it was first met (a row name, for messages).

    >>> rows = DistinctRows()
    >>> rows.add(np.array([[1, 2], [0, 0], [1, 2]]), lambda i: f"row {i + 1}").tolist()
    [0, 1, 0]
    >>> rows.counts, rows.first
    ([2.0, 1.0], ['row 1', 'row 2'])
    """

    index: dict[tuple[int, ...], int] = field(default_factory=dict)
    """Each row's position; its keys, in order, are the rows (:attr:`codes`)."""
    counts: list[float] = field(default_factory=list)
    first: list[str] = field(default_factory=list)

    @property
    def codes(self) -> list[tuple[int, ...]]:
        return list(self.index)

    def add(self, codes: np.ndarray, where: Callable[[int], str],
            weights: np.ndarray | None = None) -> np.ndarray:
        """Count ``codes``' rows (by ``weights``, else once each); each row's index."""
        first, row_of, _ = distinct_rows(codes)
        local = np.bincount(row_of, weights, minlength=len(first))
        known = np.empty(len(first), dtype=np.int64)
        for k, i in enumerate(first):
            key = tuple(codes[i].tolist())
            index = self.index.get(key)
            if index is None:
                index = self.index[key] = len(self.index)
                self.counts.append(0.0)
                self.first.append(where(int(i)))
            self.counts[index] += float(local[k])
            known[k] = index
        return known[row_of]

    def lookup(self, codes: np.ndarray) -> np.ndarray:
        """Each row's index (every row must have been added)."""
        return np.array([self.index[tuple(row)] for row in codes.tolist()], dtype=np.int64)


@dataclass
class NoisyRows:
    """Rows of (door, feature combination) pairs, for EM over noisy doors."""

    likelihood: np.ndarray
    """Each pair's weight under the detector's distribution, normalised per door."""
    row_of: np.ndarray
    """Each pair's distinct row."""
    door_of: np.ndarray
    """Each pair's door."""


@dataclass
class TrainingRows:
    """What ``fit`` learns from: the distinct rows, how many doors they count, and a
    way to list the doors again (ids, each door's row) for the repair report."""

    rows: DistinctRows
    doors: int
    door_rows: Callable[[], Iterable[tuple[Sequence[str], np.ndarray]]]
    noisy: NoisyRows | None = None

    def repaired(self, dropped: Sequence[tuple[str, ...]]) -> dict[str, tuple[str, ...]]:
        """Door id -> features left unobserved, for the doors of the repaired rows."""
        bad = np.array([bool(features) for features in dropped], dtype=bool)
        if not bad.any():
            return {}
        return {ids[i]: dropped[row_of[i]] for ids, row_of in self.door_rows()
                for i in np.flatnonzero(bad[row_of])}


def training_codes(table: DoorTable, thresholds: Thresholds | None) -> np.ndarray:
    """``(n, 7)``: each labelled door's five feature codes and two label codes."""
    return np.column_stack([feature_codes(table.boxes, thresholds), _labels(table)])


def _labels(table: DoorTable) -> np.ndarray:
    return np.column_stack([label_codes(table.actions, ACTIONS),
                            label_codes(table.points, ACTION_POINTS)])


def table_rows(table: DoorTable, thresholds: Thresholds, noise: NoiseModel,
               seed: int = 0) -> TrainingRows:
    """The training rows of doors in memory; with noise, each door's feature
    combinations weighted by the detector's distribution."""
    rows = DistinctRows()
    sigmas = door_sigmas(table, noise)
    if not sigmas.any():
        inverse = rows.add(training_codes(table, thresholds), table.names.where)
        return TrainingRows(rows, len(table), lambda: [(table.ids, inverse)])
    codes, door_of, likelihood = expected_rows(feature_distribution(
        table.boxes, sigmas, thresholds, seed=seed), _labels(table))
    row_of = rows.add(codes, lambda j: table.names.where(int(door_of[j])), likelihood)
    inverse = row_of[np.searchsorted(door_of, np.arange(len(table)))]  # a door's likeliest row
    return TrainingRows(rows, len(table), lambda: [(table.ids, inverse)],
                        NoisyRows(likelihood, row_of, door_of))


def streamed_rows(source: DoorCsvSource, thresholds: Thresholds, noise: NoiseModel,
                  seed: int = 0) -> TrainingRows:
    """The training rows of a doors CSV read in chunks (read whole if a door is noisy)."""
    rows, doors = DistinctRows(), 0
    for table in source.tables():
        if door_sigmas(table, noise).any():
            return table_rows(read_table(source.path), thresholds, noise, seed)
        rows.add(training_codes(table, thresholds), table.names.where)
        doors += len(table)

    def door_rows() -> Iterator[tuple[Sequence[str], np.ndarray]]:
        for table in source.tables():
            yield table.ids, rows.lookup(training_codes(table, thresholds))

    return TrainingRows(rows, doors, door_rows)


def weighted_examples(rows: Sequence[Mapping[str, bool]], counts: Sequence[float],
                      describe: Callable[[int], str]) -> list[Example]:
    """One learning example per distinct door, weighted by how many doors it stands for."""
    atoms = {text: parse_term(text) for text in FEATURE_ATOMS + ACTION_ATOMS + POINT_ATOMS}
    return [Example(tuple((atoms[a], v) for a, v in row.items()), describe(k), float(counts[k]))
            for k, row in enumerate(rows)]
