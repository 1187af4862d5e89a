"""Example sources read in chunks, for example files too big to hold in memory.

A source yields chunks of *distinct* examples, each weighted by how often it
occurs in the chunk, so memory grows with the distinct examples of a chunk,
not with the file; :func:`distinct_examples` merges the chunks (the learner
counts identical examples once anyway).  An example repeated in the file is
named by its first occurrence (``file:line``) in messages.

- :class:`EvidenceSource`: ProbLog evidence files, examples separated by
  ``---`` lines (:mod:`doorlog.lfi.examples`), read line by line.
- :class:`ColumnSource`: a table with one column per observed atom (its
  header is the atom), one example per row: Parquet (through pyarrow, read
  by record batch) or CSV; a value is ``true``, ``false`` or empty / null
  (not observed); Parquet boolean columns may be used as well.

A malformed row or value is an :class:`InvalidFileError` naming the file and
line (CSV) or row (Parquet), raised before the learner writes anything.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from doorlog.errors import DoorlogError, InvalidFileError
from doorlog.lfi.examples import Example, block_example
from doorlog.parser import parse_term
from doorlog.terms import Term, is_ground

if TYPE_CHECKING:  # numpy is imported by the table readers only: a learner reading an
    import numpy as np  # evidence file may never need it

CHUNK = 50_000
"""Examples (rows) per chunk by default."""


@runtime_checkable
class ExampleSource(Protocol):
    """Anything that yields chunks of distinct, weighted examples."""

    def chunks(self) -> Iterator[list[Example]]: ...


def example_source(path: str | Path, columns: bool = False, chunk: int | None = None,
                   stream: bool = False) -> str | Path | ExampleSource:
    """What to learn from, given a file: a table of columns, an evidence file read
    in chunks (with ``chunk`` or ``stream``), or the path itself (read at once)."""
    if columns:
        return ColumnSource(path, chunk or CHUNK)
    if chunk is not None or stream:
        return EvidenceSource(path, chunk or CHUNK)
    return path


def distinct_examples(source: ExampleSource) -> list[Example]:
    """The distinct examples of all chunks, weighted by their total count.

    A source with a ``distinct()`` method of its own (a table's rows merge as
    arrays, far faster than as examples) is asked for them."""
    own = getattr(source, "distinct", None)
    if own is not None:
        examples: list[Example] = own()
        return examples
    merged: dict[tuple, Example] = {}
    for chunk in source.chunks():
        _merge(merged, chunk)
    return list(merged.values())


def _merge(merged: dict[tuple, Example], examples: Iterable[Example]) -> None:
    for example in examples:
        known = merged.get(example.observations)
        merged[example.observations] = example if known is None else Example(
            known.observations, known.name, known.weight + example.weight)


class EvidenceSource:
    """A ProbLog evidence file, ``chunk`` examples at a time."""

    def __init__(self, path: str | Path, chunk: int = CHUNK):
        self.path, self.chunk = Path(path), positive(chunk)

    def chunks(self) -> Iterator[list[Example]]:
        atoms: dict[str, Term] = {}
        merged: dict[tuple, Example] = {}
        read = 0
        for first, lines in self._blocks():
            example = block_example(first, lines, atoms, str(self.path))
            if example is None:
                continue
            _merge(merged, (example,))
            read += 1
            if read == self.chunk:
                yield list(merged.values())
                merged, read = {}, 0
        if merged:
            yield list(merged.values())

    def _blocks(self) -> Iterator[tuple[int, list[str]]]:
        """(0-based first line, lines) of each block between ``---`` lines."""
        start, lines = 0, []
        try:
            with self.path.open(encoding="utf-8") as handle:
                for number, line in enumerate(handle):
                    if line.startswith("---"):
                        yield start, lines
                        start, lines = number + 1, []
                    else:
                        lines.append(line.rstrip("\n"))
        except (OSError, UnicodeDecodeError) as error:
            raise InvalidFileError(f"Cannot read examples file {self.path}: {error}") from None
        yield start, lines


class ColumnSource:
    """A table with one column per observed atom (Parquet or CSV), ``chunk`` rows at a time."""

    def __init__(self, path: str | Path, chunk: int = CHUNK):
        self.path, self.chunk = Path(path), positive(chunk)

    def chunks(self) -> Iterator[list[Example]]:
        for atoms, values, first in self._tables():
            rows, where, counts = _distinct(values)
            yield _examples(rows, where + first, counts, atoms, self._where)

    def distinct(self) -> list[Example]:
        """The distinct rows of the whole table, in the order they first occur:
        each chunk's distinct rows are merged with those seen before as code
        arrays (memory: the distinct rows), and made examples once."""
        import numpy as np

        atoms: list[Term] = []
        rows = np.zeros((0, 0), dtype=np.int8)
        where, counts = np.zeros(0, dtype=np.int64), np.zeros(0)
        for header, values, first in self._tables():
            atoms = header
            new, new_where, new_counts = _distinct(values)
            both = np.concatenate([rows, new]) if len(rows) else new
            rows, inverse = _unique_rows(both)
            where = _first_of(inverse, np.concatenate([where, new_where + first]), len(rows))
            counts = np.bincount(inverse, np.concatenate([counts, new_counts]), len(rows))
        order = np.argsort(where, kind="stable")
        return _examples(rows[order], where[order], counts[order], atoms, self._where)

    def _tables(self) -> Iterator[tuple[list[Term], np.ndarray, int]]:
        """(atoms, codes, number of the first row) per chunk."""
        tables = self._parquet() if self.path.suffix.lower() == ".parquet" else self._csv()
        atoms: list[Term] | None = None
        for header, values, first in tables:
            atoms = atoms or _atoms(header, self.path)
            yield atoms, values, first

    def _where(self, row: int) -> str:
        if self.path.suffix.lower() == ".parquet":
            return f"{self.path}: row {row}"
        return f"{self.path}:{row}"

    def _csv(self) -> Iterator[tuple[list[str], np.ndarray, int]]:
        """(header, values, line of the first row) per chunk."""
        import numpy as np

        try:
            with self.path.open(encoding="utf-8", newline="") as handle:
                reader = csv.reader(handle)
                header = next(reader, None)
                if header is None:
                    raise InvalidFileError(f"{self.path}: empty file, expected a header of atoms")
                rows: list[list[str]] = []
                first = 2
                for row in reader:
                    if len(row) != len(header):
                        raise InvalidFileError(f"{self.path}:{reader.line_num}: {len(row)} "
                                               f"values for {len(header)} columns")
                    rows.append(row)
                    if len(rows) == self.chunk:
                        yield header, _coded(np.array(rows, dtype=object), first, self._where), \
                            first
                        first, rows = first + len(rows), []
                if rows:
                    yield header, _coded(np.array(rows, dtype=object), first, self._where), first
        except (OSError, UnicodeDecodeError, csv.Error) as error:
            raise InvalidFileError(f"Cannot read examples file {self.path}: {error}") from None

    def _parquet(self) -> Iterator[tuple[list[str], np.ndarray, int]]:
        import numpy as np

        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise DoorlogError("Reading Parquet needs pyarrow: pip install "
                               "'doorlog[distributed]'") from None
        try:
            table = pq.ParquetFile(self.path)
            first = 1
            for batch in table.iter_batches(batch_size=self.chunk):
                columns = [_column_codes(c, first, self._where) for c in batch.columns]
                yield batch.schema.names, np.stack(columns, axis=1), first
                first += batch.num_rows
        except OSError as error:  # pyarrow's ArrowInvalid is an OSError too
            raise InvalidFileError(f"Cannot read examples file {self.path}: {error}") from None


def positive(chunk: int) -> int:
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise DoorlogError(f"chunk must be a whole number of 1 or more, not {chunk!r}")
    return chunk


def _atoms(header: list[str], path: Path) -> list[Term]:
    atoms = []
    for column in header:
        try:
            atom = parse_term(column)
        except DoorlogError as error:
            raise InvalidFileError(f"{path}: column {column!r} is not an atom: {error}") from None
        if type(atom) is not Term or not is_ground(atom):
            raise InvalidFileError(f"{path}: column {column!r} is not a ground atom")
        atoms.append(atom)
    if len(set(atoms)) != len(atoms):
        raise InvalidFileError(f"{path}: an atom has two columns")
    return atoms


CODES = {"true": 1, "false": 0, "": -1}


def _coded(cells: np.ndarray, first: int, where) -> np.ndarray:
    """Text cells as codes: 1 true, 0 false, -1 not observed."""
    import numpy as np

    codes = np.full(cells.shape, -2, dtype=np.int8)
    for text, code in CODES.items():
        codes[cells == text] = code
    _check(codes, cells, first, where)
    return codes


def _column_codes(column, first: int, where) -> np.ndarray:
    import numpy as np
    import pyarrow as pa

    if pa.types.is_boolean(column.type):
        values = column.to_numpy(zero_copy_only=False)
        return np.array([-1 if v is None else int(v) for v in values], dtype=np.int8) \
            if column.null_count else values.astype(np.int8)
    cells = np.array(column.fill_null("").to_pylist(), dtype=object)
    return _coded(cells[:, None], first, where)[:, 0]


def _check(codes: np.ndarray, cells: np.ndarray, first: int, where) -> None:
    import numpy as np

    bad = np.argwhere(codes == -2)
    if len(bad):
        row, column = bad[0]
        raise InvalidFileError(f"{where(first + int(row))}: value {cells[row, column]!r} "
                               f"(column {int(column) + 1}) is not true, false or empty")


def _unique_rows(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distinct rows in lexicographic order, each row's index among them).

    As ``np.unique(values, axis=0, return_inverse=True)``, by a lexsort of the
    columns, which is far faster than its sort of whole rows as opaque bytes."""
    import numpy as np

    order = np.lexsort(values.T[::-1])
    ordered = values[order]
    starts = np.ones(len(ordered), dtype=bool)
    starts[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    inverse = np.empty(len(values), dtype=np.int64)
    inverse[order] = np.cumsum(starts) - 1
    return ordered[starts], inverse


def _first_of(inverse: np.ndarray, rows: np.ndarray, count: int) -> np.ndarray:
    """The least of ``rows`` mapped to each of ``count`` distinct rows."""
    import numpy as np

    first = np.full(count, np.iinfo(np.int64).max)
    np.minimum.at(first, inverse, rows)
    return first


def _distinct(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(distinct rows, 0-based row of each one's first occurrence, counts)."""
    import numpy as np

    rows, inverse = _unique_rows(values)
    return (rows, _first_of(inverse, np.arange(len(values)), len(rows)),
            np.bincount(inverse, minlength=len(rows)).astype(float))


def _examples(rows: np.ndarray, where: np.ndarray, counts: np.ndarray, atoms: list[Term],
              name) -> list[Example]:
    """Distinct rows of codes as examples weighted by their counts, named by ``name``
    of their first row; a row observing nothing is no example."""
    pairs = [((atom, False), (atom, True)) for atom in atoms]
    return [Example(tuple(pairs[j][v] for j, v in enumerate(row) if v >= 0),
                    name(int(i)), float(n))
            for row, i, n in zip(rows.tolist(), where.tolist(), counts.tolist(), strict=True)
            if max(row) >= 0]
