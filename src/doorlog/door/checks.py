"""Every check of door rows, one numpy pass per check over a whole column.

:class:`TableChecks` runs the checks in a row's order -- id, the door box's
coordinates and shape, the handle box's, the handle inside the door, the two
labels, a unique id -- each over all rows at once, and ``raise_first`` raises
the error a row-by-row check would: the first failing check of the first
failing row, named by the input's :class:`~doorlog.door.rows.RowNames`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from doorlog.door.rows import (
    BadBox,
    BadCoordinate,
    BadRow,
    DataError,
    EmptyBox,
    HandleOutsideDoor,
    MissingColumn,
    RowNames,
    UnknownLabel,
)

MIN_SIDE = 1e-9
"""Smallest side a box may have, relative to max(1, its largest |coordinate|).

Coordinates are pixels, or fractions of the image for normalised detections;
a side of a billionth of either is no measurement, and the features -- ratios
of sides -- would be rounding noise (or 0/0, as a 1e-300 box's area was).
"""


class _Missing:
    """A cell the row does not have (a short CSV row, a dict without the key)."""

    def __repr__(self) -> str:
        return "<missing>"


ABSENT = _Missing()


class TableChecks:
    """The checks of ``n`` rows named by ``names`` (see the module docstring)."""

    def __init__(self, n: int, names: RowNames):
        self.n, self.names = n, names
        self._failures: list[tuple[np.ndarray, object]] = []

    def fail(self, bad: np.ndarray, describe: Callable[[int], DataError]) -> None:
        """Record a check: ``bad`` flags rows, ``describe(i)`` gives row i's error."""
        if bad.any():
            self._failures.append((bad, describe))

    def raise_first(self) -> None:
        if not self._failures:
            return
        first = min(int(np.argmax(bad)) for bad, _ in self._failures)
        describe = next(d for bad, d in self._failures if bad[first])
        raise describe(first)

    def _cell_errors(self, problems: dict[int, tuple[type[DataError], str]],
                     column: str | None) -> None:
        bad = np.zeros(self.n, dtype=bool)
        bad[list(problems)] = True
        self.fail(bad, lambda i: self.names.error(*problems[i], i, column))

    def ids(self, cells: Sequence[object] | None) -> list[str]:
        if cells is None:
            return [self.names.default_id(i) for i in range(self.n)]
        if set(map(type, cells)) <= {str}:
            ids = [cell.strip() for cell in cells]
            if "" not in ids:
                return ids
        ids, problems = [], {}
        for i, cell in enumerate(cells):
            if cell is ABSENT:
                ids.append(self.names.default_id(i))
                continue
            text = as_text(cell)
            if not text:
                problems[i] = (BadRow, "the id is empty")
            ids.append(text)
        self._cell_errors(problems, "id")
        return ids

    def coordinates(self, cells: Sequence[object] | None, column: str) -> np.ndarray:
        """The column as floats; NaN where a cell is missing or bad (and recorded)."""
        if cells is None:
            cells = [ABSENT] * self.n
        values = _floats(cells)
        if values is None:
            values = np.full(self.n, np.nan)
            problems = {}
            for i, cell in enumerate(cells):
                value, problem = _coordinate(cell)
                if problem is None:
                    values[i] = value
                else:
                    problems[i] = problem
            self._cell_errors(problems, column)
        else:
            self.fail(~np.isfinite(values),
                      lambda i: self.names.error(*_coordinate(cells[i])[1], i, column))
        return values

    def box(self, box: np.ndarray, prefix: str) -> None:
        xmin, ymin, xmax, ymax = box.T
        for low, high, axis in ((xmin, xmax, "x"), (ymin, ymax, "y")):
            self.fail(low >= high, lambda i, low=low, high=high, axis=axis: self.names.error(
                EmptyBox, f"{prefix}_{axis}min ({low[i]:g}) must be below {prefix}_{axis}max "
                f"({high[i]:g})", i, f"{prefix}_{axis}min"))
        scale = np.maximum(1.0, np.abs(box).max(axis=1)) if len(box) else np.ones(0)
        with np.errstate(over="ignore", invalid="ignore"):
            for side, name in ((xmax - xmin, "wide"), (ymax - ymin, "high")):
                self.fail(~np.isfinite(side) & ~np.isnan(box).any(axis=1),
                          lambda i, side=side, name=name: self.names.error(
                              BadBox, f"the {prefix} box is too large: how {name} it is "
                              "overflows a float", i))
                self.fail(side < MIN_SIDE * scale, lambda i, side=side, name=name:
                          self.names.error(BadBox, f"the {prefix} box is only {side[i]:g} "
                                           f"{name}: too small to measure (a side must be at "
                                           f"least {MIN_SIDE * scale[i]:g}, a billionth of "
                                           "the box's scale)", i))

    def inside(self, boxes: np.ndarray, min_inside: float) -> None:
        """Share of the handle's area inside the door, as a product of the two
        axes' shares (an area of two tiny sides would underflow to 0)."""
        door, handle = boxes[:, :4], boxes[:, 4:]
        with np.errstate(invalid="ignore", over="ignore"):
            share = np.ones(len(boxes))
            for lo, hi in ((0, 2), (1, 3)):
                overlap = np.minimum(door[:, hi], handle[:, hi]) - np.maximum(door[:, lo],
                                                                              handle[:, lo])
                share *= np.maximum(overlap, 0.0) / (handle[:, hi] - handle[:, lo])
        self.fail(share < min_inside - 1e-9, lambda i: self.names.error(
            HandleOutsideDoor, f"only {share[i]:.1%} of the handle box lies inside the door "
            f"box (at least {min_inside:.0%} must)", i, _overhanging_side(door[i], handle[i])))

    def labels(self, cells: Sequence[object] | None, column: str, known: tuple[str, ...],
               required: bool) -> list[str | None]:
        if cells is None:
            cells = [ABSENT] * self.n
        allowed = set(known)
        if set(map(type, cells)) <= {str}:  # text (a CSV): check the distinct values only
            values = [cell.strip() or None for cell in cells]
            distinct = set(values)
            if distinct <= allowed | ({None} if not required else set()):
                return values
        values = []
        problems = {}
        for i, cell in enumerate(cells):
            if cell is ABSENT and required:
                problems[i] = (MissingColumn, "the row has no value for this column")
                values.append(None)
                continue
            text = as_text(cell)
            if not text:
                if required:
                    problems[i] = (UnknownLabel, "the label is empty (training doors need one)")
                values.append(None)
            elif text in allowed:
                values.append(text)
            else:
                problems[i] = (UnknownLabel, f"{text!r} is not one of {', '.join(known)}")
                values.append(None)
        self._cell_errors(problems, column)
        return values

    def unique(self, ids: list[str]) -> None:
        if len(set(ids)) == len(ids):
            return
        first: dict[str, int] = {}
        problems = {}
        for i, identifier in enumerate(ids):
            if identifier in first:
                problems[i] = (BadRow, f"id {identifier!r} is already used on "
                               f"{self.names.row_name(first[identifier])}")
            else:
                first[identifier] = i
        self._cell_errors(problems, "id")


def _overhanging_side(door: np.ndarray, handle: np.ndarray) -> str:
    """The handle column that sticks out furthest past the door box."""
    overhang = {"handle_xmin": door[0] - handle[0], "handle_ymin": door[1] - handle[1],
                "handle_xmax": handle[2] - door[2], "handle_ymax": handle[3] - door[3]}
    return max(overhang, key=overhang.__getitem__)


def _is_blank(cell: object) -> bool:
    """None, a missing cell, or a missing value of pandas or numpy (NaN, NA)."""
    if cell is None or cell is ABSENT:
        return True
    if isinstance(cell, float):
        return cell != cell
    return type(cell).__name__ in ("NAType", "NaTType")


def as_text(cell: object) -> str:
    """A cell as stripped text; a blank cell (None, missing, NaN, NA) as ''."""
    if type(cell) is str:
        return cell.strip()
    return "" if _is_blank(cell) else str(cell).strip()


def _floats(cells: Sequence[object]) -> np.ndarray | None:
    """The cells as floats in one pass, or None if one is not a number (or is a
    bool, which float() would take as 0 or 1): then each cell is looked at."""
    if bool in set(map(type, cells)):
        return None
    try:
        return np.fromiter(map(float, cells), dtype=float, count=len(cells))
    except (TypeError, ValueError):
        return None


def _coordinate(cell: object) -> tuple[float, tuple[type[DataError], str] | None]:
    """A cell as a finite float, or what is wrong with it."""
    if cell is ABSENT:
        return np.nan, (MissingColumn, "the row has no value for this column")
    if isinstance(cell, bool):
        return np.nan, (BadCoordinate, f"{cell!r} is not a number")
    if isinstance(cell, str) or _is_blank(cell):
        text = as_text(cell)
        if not text:
            return np.nan, (BadCoordinate, "the coordinate is empty")
    else:
        text = cell
    try:
        value = float(text)
    except (TypeError, ValueError):
        return np.nan, (BadCoordinate, f"{text!r} is not a number")
    if not np.isfinite(value):
        return np.nan, (BadCoordinate, f"{cell!r} is not a finite number")
    return value, None
