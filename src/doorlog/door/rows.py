"""How the user knows a row of door data, so that every error can name it.

A door reaches doorlog as a CSV line, a list item, a DataFrame row, a row of
an ``(n, 8)`` array with its labels in ``y``, or two boxes typed on the
command line.  Each input gets a :class:`RowNames` that turns (row position,
column) into the words its user would look for: ``doors.csv, row 5, column
door_xmin``, ``rows[3], column action``, ``X.loc['dd005'], column
handle_ymax``, ``X[3, 2] (door_xmax)``, ``--handle YMIN``.  Positions are
0-based everywhere inside doorlog; only the names differ.
"""

from __future__ import annotations

from collections.abc import Sequence

from doorlog.errors import DoorlogError

BOX_COLUMNS: tuple[str, ...] = (
    "door_xmin", "door_ymin", "door_xmax", "door_ymax",
    "handle_xmin", "handle_ymin", "handle_xmax", "handle_ymax",
)
LABEL_COLUMNS: tuple[str, ...] = ("action", "action_point")


class DataError(DoorlogError, ValueError):
    """Door data that cannot be used (a ValueError too, as numpy and scikit-learn
    users expect); the message says where, as the user knows it.

    ``row`` is that row's key (a CSV line number, a list or array position
    counted from 0, a DataFrame index label; None for the file as a whole or a
    door typed on the command line), ``column`` the column's name.
    """

    def __init__(self, problem: str, where: str, row: int | str | None = None,
                 column: str | None = None):
        self.where = where
        self.row = row
        self.column = column
        super().__init__(f"{where}: {problem}")


class MissingColumn(DataError):
    """A required column is absent from the header or from a row."""


class BadCoordinate(DataError):
    """A box coordinate that is empty, not a number, or not finite."""


class BadBox(DataError):
    """A box that is not a usable measurement (empty, too small or too large)."""


class EmptyBox(BadBox):
    """A box whose minimum is not below its maximum (xmin >= xmax or ymin >= ymax)."""


class HandleOutsideDoor(DataError):
    """Less than the required share of the handle box lies inside the door box."""


class UnknownLabel(DataError):
    """An action or action point outside the label sets, or a missing one."""


class BadRow(DataError):
    """A row with more cells than the header, or an empty or duplicate id."""


class RowNames:
    """Names rows of one input for messages (see the module docstring)."""

    def __init__(self, source: str):
        self.source = source

    def key(self, position: int) -> int | str | None:
        """The row as the user knows it (what ``DataError.row`` holds)."""
        return position

    def where(self, position: int | None, column: str | None = None) -> str:
        """Words naming the row (None: the whole input) and the column."""
        where = self.source if position is None else self._row(position)
        return where + (f", column {column}" if column else "")

    def _row(self, position: int) -> str:
        return f"{self.source}[{position}]"

    def row_name(self, position: int) -> str:
        """The row alone, to refer back to it from another row's message."""
        return self._row(position)

    def default_id(self, position: int) -> str:
        """The id of a row that has none."""
        return str(self.key(position))

    def error(self, kind: type[DataError], problem: str, position: int | None,
              column: str | None = None) -> DataError:
        key = None if position is None else self.key(position)
        return kind(problem, self.where(position, column), key, column)


class CsvRows(RowNames):
    """A CSV file: rows as a spreadsheet numbers them (the header is row 1)."""

    def __init__(self, source: str, lines: Sequence[int]):
        super().__init__(source)
        self.lines = lines

    def key(self, position: int) -> int:
        return self.lines[position]

    def _row(self, position: int) -> str:
        return f"{self.source}, row {self.lines[position]}"

    def row_name(self, position: int) -> str:
        return f"row {self.lines[position]}"

    def default_id(self, position: int) -> str:
        return f"row {self.lines[position]}"


class IndexRows(RowNames):
    """A DataFrame: rows by their index labels, as ``frame.loc[label]`` finds them."""

    def __init__(self, source: str, labels: Sequence[object]):
        super().__init__(source)
        self.labels = labels

    def key(self, position: int) -> object:
        return self.labels[position]

    def _row(self, position: int) -> str:
        return f"{self.source}.loc[{self.labels[position]!r}]"


class ArrayRows(RowNames):
    """An array: a cell by its position, ``X[3, 2] (door_xmax)``."""

    def __init__(self, source: str, columns: Sequence[str]):
        super().__init__(source)
        self.columns = tuple(columns)

    def where(self, position: int | None, column: str | None = None) -> str:
        if position is None or column not in self.columns:
            return super().where(position, column)
        return f"{self.source}[{position}, {self.columns.index(column)}] ({column})"


class CommandLineRows(RowNames):
    """One door typed as ``--door XMIN YMIN XMAX YMAX --handle ...``: the option names it."""

    def __init__(self) -> None:
        super().__init__("--door/--handle")

    def key(self, position: int) -> None:
        return None

    def where(self, position: int | None, column: str | None = None) -> str:
        if column in BOX_COLUMNS:
            box, end = column.split("_")
            return f"--{box} {end.upper()}"
        return self.source

    def default_id(self, position: int) -> str:
        return "door"


class JoinedRows(RowNames):
    """Boxes from one input (``X``), labels from another (``y``)."""

    def __init__(self, boxes: RowNames, labels: RowNames):
        super().__init__(boxes.source)
        self.boxes, self.labels = boxes, labels

    def key(self, position: int) -> int | str | None:
        return self.boxes.key(position)

    def where(self, position: int | None, column: str | None = None) -> str:
        names = self.labels if column in LABEL_COLUMNS else self.boxes
        return names.where(position, column)

    def default_id(self, position: int) -> str:
        return self.boxes.default_id(position)

    def error(self, kind: type[DataError], problem: str, position: int | None,
              column: str | None = None) -> DataError:
        names = self.labels if column in LABEL_COLUMNS else self.boxes
        return names.error(kind, problem, position, column)
