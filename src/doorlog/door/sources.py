"""A doors CSV read in chunks: an example source for :func:`doorlog.lfi.learn`, and
a training set for ``DoorModel.fit`` (:mod:`doorlog.door.training`).

Each door is the door theory's evidence -- its five discretised features and
two labels, one-hot (:func:`doorlog.door.counting.evidence`) -- and the
distinct doors of a chunk are weighted by their count, as
:meth:`DoorModel.fit` counts them, so a file of millions of detections costs
memory for one chunk of rows and the (at most 405 x 40) distinct doors.  No
door is repaired or left out here: a door the theory cannot explain is the
learner's to skip and report (or, with ``strict``, to refuse), unlike
``DoorModel.fit``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from doorlog.door.counting import distinct_rows, evidence
from doorlog.door.data import DoorTable, read_tables
from doorlog.door.features import Thresholds
from doorlog.door.training import training_codes, weighted_examples
from doorlog.lfi.examples import Example
from doorlog.lfi.sources import CHUNK, positive


class DoorCsvSource:
    """A labelled doors CSV (the columns of ``data/doors.csv``), ``chunk`` doors at a time.

    ``thresholds`` discretise the doors of :meth:`chunks` (for ``learn()``);
    ``DoorModel.fit`` reads :meth:`tables` and discretises with its own.
    """

    def __init__(self, path: str | Path, thresholds: Thresholds | None = None,
                 chunk: int = CHUNK):
        self.path, self.thresholds, self.chunk = Path(path), thresholds, positive(chunk)

    def tables(self) -> Iterator[DoorTable]:
        """The checked doors, ``chunk`` at a time (no empty table)."""
        return (table for table in read_tables(self.path, self.chunk) if len(table))

    def chunks(self) -> Iterator[list[Example]]:
        for table in self.tables():
            codes = training_codes(table, self.thresholds)
            first, _, counts = distinct_rows(codes)
            names = [table.names.where(int(i)) for i in first]
            yield weighted_examples([evidence(codes[i]) for i in first], counts,
                                    names.__getitem__)
