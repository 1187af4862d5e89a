"""Door model inputs in every form a user has them, as one checked DoorTable.

``X`` is the eight box coordinates (``BOX_COLUMNS``) of each door: an array of
shape ``(n, 8)``, or a DataFrame with those columns (others are kept as
metadata; ``id`` names the doors).  ``y`` is the two labels (action, action
point): an ``(n, 2)`` array, a list of pairs, or a DataFrame (its ``action``
and ``action_point`` columns, or its two columns in that order).  Without
``y``, ``X`` may also be rows carrying their labels, as the CSV does: a list of
dicts or :class:`Door` objects, or a DataFrame with the label columns.

Errors name a row as that input's user knows it (:mod:`doorlog.door.rows`).
pandas is never imported: a DataFrame is recognised by its ``columns``,
``index`` and ``iloc``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from doorlog.door.data import (
    ABSENT,
    BOX_COLUMNS,
    LABEL_COLUMNS,
    MIN_HANDLE_INSIDE,
    DataError,
    Door,
    DoorTable,
    MissingColumn,
    table_from_columns,
)
from doorlog.door.rows import ArrayRows, IndexRows, JoinedRows, RowNames


class BadShape(DataError):
    """``X`` or ``y`` of the wrong shape (or of different lengths)."""


def is_dataframe(value: object) -> bool:
    return all(hasattr(value, name) for name in ("columns", "index", "iloc"))


def as_table(X: object, y: object = None, *, require_labels: bool,
             min_inside: float = MIN_HANDLE_INSIDE) -> tuple[DoorTable, list[str] | None]:
    """The doors of ``X`` (labels from ``y`` when given), checked; and the
    DataFrame's column names, if ``X`` is one (scikit-learn's ``feature_names_in_``)."""
    if isinstance(X, DoorTable) and y is None:
        if require_labels:
            X.require_labels()
        return X, None
    feature_names = [str(c) for c in X.columns] if is_dataframe(X) else None
    columns, names = _x_columns(X, with_labels=y is None)
    n = _length(columns, X)
    if y is not None:
        labels, label_names = _y_columns(y)
        if _length(labels, y) != n:
            raise BadShape(f"X has {n} rows but y has {_length(labels, y)}", "X, y")
        columns |= labels
        names = JoinedRows(names, label_names)
    if require_labels and y is None and is_dataframe(X):
        for column in LABEL_COLUMNS:
            if column not in columns:
                raise MissingColumn("the DataFrame has no such column (the training labels; "
                                    "or give them as y)", f"X, column {column}", None, column)
    table = table_from_columns(columns, n, names, require_labels=require_labels,
                               min_inside=min_inside)
    return table, feature_names


def _length(columns: Mapping[str, Sequence[object]], source: object) -> int:
    lengths = {len(c) for c in columns.values()}
    return lengths.pop() if lengths else len(source)


def _x_columns(X, with_labels: bool) -> tuple[dict[str, Sequence[object]], RowNames]:
    if is_dataframe(X):
        missing = [c for c in BOX_COLUMNS if c not in X.columns]
        if missing:
            raise MissingColumn("the DataFrame has no such column (X needs the eight box "
                                f"coordinates: {', '.join(BOX_COLUMNS)})",
                                f"X, column {missing[0]}", None, missing[0])
        keep = [c for c in X.columns if with_labels or c not in LABEL_COLUMNS]
        return {str(c): X[c].tolist() for c in keep}, IndexRows("X", list(X.index))
    if isinstance(X, Sequence) and not isinstance(X, str) and X and all(
            isinstance(r, Door) for r in X):
        table = DoorTable.from_doors(X, RowNames("X"))
        columns = {"id": table.ids, **{c: table.boxes[:, j].tolist()
                                       for j, c in enumerate(BOX_COLUMNS)}}
        if with_labels:
            columns |= {"action": table.actions, "action_point": table.points}
        return columns | dict(table.extra), RowNames("X")
    rows = list(X) if not isinstance(X, np.ndarray) else X
    if len(rows) and all(isinstance(r, Mapping) for r in rows):
        keys = list(dict.fromkeys(k for row in rows for k in row))
        keep = [k for k in keys if with_labels or k not in LABEL_COLUMNS]
        return {k: [row.get(k, ABSENT) for row in rows] for k in keep}, RowNames("X")
    array = _two_columns(rows, "X", len(BOX_COLUMNS), "the eight box coordinates "
                         f"({', '.join(BOX_COLUMNS)})")
    return {c: array[:, j].tolist() for j, c in enumerate(BOX_COLUMNS)}, ArrayRows(
        "X", BOX_COLUMNS)


def _y_columns(y) -> tuple[dict[str, Sequence[object]], RowNames]:
    if is_dataframe(y):
        names = IndexRows("y", list(y.index))
        if all(c in y.columns for c in LABEL_COLUMNS):
            return {c: y[c].tolist() for c in LABEL_COLUMNS}, names
        if len(y.columns) == len(LABEL_COLUMNS):
            return {c: y[k].tolist() for c, k in zip(LABEL_COLUMNS, y.columns,
                                                     strict=True)}, names
        raise BadShape(f"y needs the columns {', '.join(LABEL_COLUMNS)} (or two columns in "
                       f"that order); it has {', '.join(map(str, y.columns))}", "y")
    array = _two_columns(y, "y", len(LABEL_COLUMNS), "action, action point")
    return {c: array[:, j].tolist() for j, c in enumerate(LABEL_COLUMNS)}, ArrayRows(
        "y", LABEL_COLUMNS)


def _two_columns(values, name: str, width: int, meaning: str) -> np.ndarray:
    try:
        array = np.asarray(values, dtype=object)
    except ValueError as error:  # ragged rows
        raise BadShape(f"{name} is not a table of {width} columns ({error})", name) from None
    if array.ndim == 2 and array.shape[1] == width:
        return array
    if array.ndim == 1 and array.shape[0] == 0:
        return array.reshape(0, width)
    shape = "x".join(map(str, array.shape))
    raise BadShape(f"{name} must have shape (n, {width}): {meaning}; got shape ({shape})",
                   name)
