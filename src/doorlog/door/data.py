"""Doors as the robot sees them: two bounding boxes and, for training, two labels.

``load_doors`` reads the project's CSV (``data/doors.csv``, described in
``data/README.md``); ``doors_from_rows`` takes rows a Python user already has
(dicts keyed by the same column names).  Every row is checked, and the first bad
row stops loading with a :class:`DataError` that names the row as its user
knows it (:mod:`doorlog.door.rows`: the CSV row as a spreadsheet numbers it,
the list position, the DataFrame index) and the column: nothing is dropped,
clipped or guessed.  An ``id`` column is optional; a row without one is called
by its name (``row 5``, its position, its index label).

Doors are checked and held column by column (:class:`DoorTable`,
:mod:`doorlog.door.checks`), so 100,000 rows cost a few numpy passes, not
100,000 Python checks; the error is the one a row-by-row check would give.
"""

from __future__ import annotations

import csv
import pathlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from operator import itemgetter
from types import MappingProxyType

import numpy as np

from doorlog.door.checks import ABSENT, MIN_SIDE, TableChecks, as_text
from doorlog.door.rows import (
    BOX_COLUMNS,
    LABEL_COLUMNS,
    BadBox,
    BadCoordinate,
    BadRow,
    CsvRows,
    DataError,
    EmptyBox,
    HandleOutsideDoor,
    MissingColumn,
    RowNames,
    UnknownLabel,
)

__all__ = ["ACTIONS", "ACTION_POINTS", "BOX_COLUMNS", "LABEL_COLUMNS", "MIN_HANDLE_INSIDE",
           "MIN_SIDE", "ABSENT", "BadBox", "BadCoordinate", "BadRow", "Box", "DataError", "Door",
           "DoorTable", "EmptyBox", "HandleOutsideDoor", "MissingColumn", "UnknownLabel",
           "doors_from_rows", "load_doors", "read_table", "shipped_doors",
           "table_from_columns", "table_from_rows", "TASKS", "CLASSES"]

ACTIONS: tuple[str, ...] = ("in", "out", "left", "right", "up", "down", "turnc", "turncc")
"""The paper's eight opening actions (ProbLog atoms, in the paper's order)."""

ACTION_POINTS: tuple[str, ...] = ("up", "down", "left", "right", "center")
"""Where on the handle the robot acts (ProbLog atoms, in the paper's order)."""

TASKS: tuple[str, ...] = LABEL_COLUMNS
"""The two predictions: the label columns of a door table."""

CLASSES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {"action": ACTIONS, "action_point": ACTION_POINTS})
"""Each task's classes, in the paper's order."""

MIN_HANDLE_INSIDE = 0.8
"""Least share of the handle box's area that must lie inside the door box.

The rows of ``data/doors.csv`` were selected from DoorDetect with exactly this
rule (see ``data/README.md``), and 4 of the 60 need it: a lever or knob sticks
out over the door's edge, or the door box was drawn to the leaf and the handle
box to the rose (dd027 has 80% inside, dd060 and dd077 82%, dd159 83%).  A
stricter 90% would reject real, correctly labelled doors; anything much lower
would let through a handle that belongs to a neighbouring door.
"""

@dataclass(frozen=True, slots=True)
class Box:
    """An axis-aligned box in image pixels; y grows downward."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    @property
    def width(self) -> float:
        return self.xmax - self.xmin

    @property
    def height(self) -> float:
        return self.ymax - self.ymin

    @property
    def area(self) -> float:
        return self.width * self.height

    def overlap_area(self, other: Box) -> float:
        """Area of the intersection of the two boxes (0 when they are apart)."""
        width = min(self.xmax, other.xmax) - max(self.xmin, other.xmin)
        height = min(self.ymax, other.ymax) - max(self.ymin, other.ymin)
        return max(width, 0.0) * max(height, 0.0)


@dataclass(frozen=True)
class Door:
    """One door: its box, its handle's box, and (for training) the two labels.

    ``metadata`` keeps every other column of the row as text (``source_image``,
    ``handle_type``, ``label_confidence``, ...) for analysis only: a model must
    not use it, since the robot sees nothing but the boxes.
    """

    id: str
    door: Box
    handle: Box
    action: str | None = None
    action_point: str | None = None
    metadata: Mapping[str, str] = field(default_factory=dict, compare=False, hash=False)


@dataclass(frozen=True, eq=False)
class DoorTable:
    """Checked doors, column by column: what the door model reads.

    ``boxes`` is ``(n, 8)`` in ``BOX_COLUMNS`` order; labels are None where a
    row has none; ``extra`` holds every other column as given, turned into
    text only when a :class:`Door` is built from it.
    """

    ids: list[str]
    boxes: np.ndarray
    actions: list[str | None]
    points: list[str | None]
    names: RowNames
    extra: Mapping[str, Sequence[object]] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def labelled(self) -> bool:
        """Whether every door has both labels."""
        return None not in self.actions and None not in self.points

    def require_labels(self) -> None:
        """Raise UnknownLabel for the first door without a label."""
        for column, labels in zip(LABEL_COLUMNS, (self.actions, self.points), strict=True):
            if None in labels:
                raise self.names.error(UnknownLabel, "the label is empty (training doors "
                                       "need one)", labels.index(None), column)

    def door(self, i: int) -> Door:
        door, handle = (Box(*map(float, self.boxes[i, k:k + 4])) for k in (0, 4))
        metadata = {name: as_text(cells[i]) for name, cells in self.extra.items()}
        return Door(self.ids[i], door, handle, self.actions[i], self.points[i], metadata)

    def doors(self) -> list[Door]:
        return [self.door(i) for i in range(len(self))]

    @classmethod
    def from_doors(cls, doors: Sequence[Door], names: RowNames | None = None) -> DoorTable:
        """A table of doors already checked (their boxes and labels as they are)."""
        boxes = np.array([[d.door.xmin, d.door.ymin, d.door.xmax, d.door.ymax,
                           d.handle.xmin, d.handle.ymin, d.handle.xmax, d.handle.ymax]
                          for d in doors], dtype=float).reshape(len(doors), 8)
        keys = sorted({k for d in doors for k in d.metadata})
        extra = {k: [d.metadata.get(k, "") for d in doors] for k in keys}
        return cls([d.id for d in doors], boxes, [d.action for d in doors],
                   [d.action_point for d in doors], names or RowNames("doors"), extra)

    def take(self, positions: Sequence[int]) -> DoorTable:
        """The doors at these positions; messages about them still name each
        door by its row in the original input."""
        index = list(positions)
        names = _Renumbered(self.names, index)
        return DoorTable([self.ids[i] for i in index], self.boxes[index],
                         [self.actions[i] for i in index], [self.points[i] for i in index],
                         names, {k: [v[i] for i in index] for k, v in self.extra.items()})


class _Renumbered(RowNames):
    """A subset's positions named as the rows they came from."""

    def __init__(self, names: RowNames, positions: list[int]):
        super().__init__(names.source)
        self.inner, self.positions = names, positions

    def key(self, position: int) -> int | str | None:
        return self.inner.key(self.positions[position])

    def where(self, position: int | None, column: str | None = None) -> str:
        return self.inner.where(None if position is None else self.positions[position], column)

    def row_name(self, position: int) -> str:
        return self.inner.row_name(self.positions[position])

    def error(self, kind: type[DataError], problem: str, position: int | None,
              column: str | None = None) -> DataError:
        return self.inner.error(kind, problem,
                                None if position is None else self.positions[position], column)


# --- reading ------------------------------------------------------------------------

def shipped_doors() -> pathlib.Path:
    """The 60 doors shipped inside the package (``data/doors.csv`` of the checkout
    links to them), so an installed doorlog finds them from any folder."""
    return pathlib.Path(str(resources.files("doorlog") / "data" / "doors.csv"))


def load_doors(path: str | pathlib.Path, *, require_labels: bool = True,
               min_inside: float = MIN_HANDLE_INSIDE) -> list[Door]:
    """Read and check every row of a doors CSV (UTF-8, header on line 1).

    With ``require_labels=False`` (doors to predict) the label columns may be
    absent or empty; a label that is given must still be a known one.  Blank
    lines are skipped (they hold no door) but still counted in row numbers.
    """
    return read_table(path, require_labels=require_labels, min_inside=min_inside).doors()


def read_table(path: str | pathlib.Path, *, require_labels: bool = True,
               min_inside: float = MIN_HANDLE_INSIDE) -> DoorTable:
    """:func:`load_doors`, as a :class:`DoorTable`."""
    [table] = read_tables(path, require_labels=require_labels, min_inside=min_inside)
    return table


def read_tables(path: str | pathlib.Path, chunk: int | None = None, *,
                require_labels: bool = True,
                min_inside: float = MIN_HANDLE_INSIDE) -> Iterator[DoorTable]:
    """:func:`read_table` ``chunk`` doors at a time (all at once by default; at
    least one table, maybe empty); errors name the row as in the whole file."""
    source = str(path)
    try:
        with pathlib.Path(path).open(newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle)
            header = _read_header(reader, source, require_labels)
            checked = {"id", *BOX_COLUMNS, *LABEL_COLUMNS}
            for lines, cells in _read_rows(reader, source, header, chunk):
                columns = {name: list(map(itemgetter(j), cells)) if name in checked
                           else _Column(cells, j) for j, name in enumerate(header)}
                yield table_from_columns(columns, len(lines), CsvRows(source, lines),
                                         require_labels=require_labels, min_inside=min_inside)
    except OSError as error:
        raise DataError(f"cannot read the file ({error.strerror or error})", source) from None
    except UnicodeDecodeError:
        raise DataError("the file is not UTF-8 text", source) from None


class _Column(Sequence):
    """One column of the rows, read when asked: the columns no check needs
    (``source_image``, ...) are never copied out of 100,000 rows."""

    def __init__(self, rows: list[list[str]], index: int):
        self.rows, self.index = rows, index

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, i: int | slice) -> str | list[str]:  # type: ignore[override]
        if isinstance(i, slice):
            return [row[self.index] for row in self.rows[i]]
        return self.rows[i][self.index]


def _read_header(reader, source: str, require_labels: bool) -> list[str]:
    header = next(reader, None)
    if header is None:
        raise MissingColumn("the file is empty; it needs a header row", f"{source}, row 1", 1)
    header = [name.strip() for name in header]
    _check_header(header, source, require_labels)
    return header


def _read_rows(reader, source: str, header: list[str],
               chunk: int | None) -> Iterator[tuple[list[int], list[list[str]]]]:
    """(spreadsheet row numbers, padded cells) of the non-blank rows, ``chunk``
    rows at a time (all by default); at least one, maybe empty, chunk."""
    lines, rows, chunks = [], [], 0
    line = reader.line_num + 1
    try:
        for cells in reader:
            if cells and (cells[0].strip() or "".join(cells).strip()):
                if len(cells) > len(header):
                    raise BadRow(f"the row has {len(cells)} cells but the header only "
                                 f"{len(header)}", f"{source}, row {line}", line)
                if len(cells) < len(header):
                    cells = cells + [ABSENT] * (len(header) - len(cells))
                lines.append(line)
                rows.append(cells)
                if len(rows) == chunk:
                    yield lines, rows
                    lines, rows, chunks = [], [], chunks + 1
            line = reader.line_num + 1
    except csv.Error as error:
        raise BadRow(f"not readable as CSV ({error})", f"{source}, row {line}", line) from None
    if rows or not chunks:
        yield lines, rows


def _check_header(header: list[str], source: str, require_labels: bool) -> None:
    where = f"{source}, row 1"
    for column in (*BOX_COLUMNS, *(LABEL_COLUMNS if require_labels else ())):
        if column not in header:
            raise MissingColumn("the header has no such column", f"{where}, column {column}",
                                1, column)
    seen: set[str] = set()
    for name in header:
        if name in seen:
            raise BadRow("the header names this column twice", f"{where}, column {name}",
                         1, name)
        seen.add(name)


def doors_from_rows(rows: Iterable[Mapping[str, object]], *, source: str = "rows",
                    require_labels: bool = True,
                    min_inside: float = MIN_HANDLE_INSIDE) -> list[Door]:
    """Check rows already parsed into dicts (values: text or numbers); errors name a
    row by its position in ``rows``, counted from 0 (``rows[3], column door_xmin``)."""
    return table_from_rows(rows, RowNames(source), require_labels=require_labels,
                           min_inside=min_inside).doors()


def table_from_rows(rows: Iterable[Mapping[str, object]], names: RowNames, *,
                    require_labels: bool = True,
                    min_inside: float = MIN_HANDLE_INSIDE) -> DoorTable:
    """:func:`doors_from_rows`, as a :class:`DoorTable` named by ``names``."""
    rows = list(rows)
    keys = list(dict.fromkeys(k for row in rows for k in row))
    columns = {k: [row.get(k, ABSENT) for row in rows] for k in keys}
    return table_from_columns(columns, len(rows), names, require_labels=require_labels,
                              min_inside=min_inside)


def table_from_columns(columns: Mapping[str, Sequence[object]], n: int, names: RowNames, *,
                       require_labels: bool = True,
                       min_inside: float = MIN_HANDLE_INSIDE) -> DoorTable:
    """Check ``n`` rows given column by column (a column may be absent, a cell
    ``ABSENT``) and hold them as a table; raise the first row's first fault."""
    checks = TableChecks(n, names)
    ids = checks.ids(columns.get("id"))
    boxes = np.empty((n, len(BOX_COLUMNS)))
    for start, prefix in ((0, "door"), (4, "handle")):
        for j in range(start, start + 4):
            boxes[:, j] = checks.coordinates(columns.get(BOX_COLUMNS[j]), BOX_COLUMNS[j])
        checks.box(boxes[:, start:start + 4], prefix)
    checks.inside(boxes, min_inside)
    actions = checks.labels(columns.get("action"), "action", ACTIONS, require_labels)
    points = checks.labels(columns.get("action_point"), "action_point", ACTION_POINTS,
                           require_labels)
    checks.unique(ids)
    checks.raise_first()
    known = {"id", *BOX_COLUMNS, *LABEL_COLUMNS}
    extra = {str(k): v for k, v in columns.items() if k not in known}
    return DoorTable(ids, boxes, actions, points, names, extra)
