"""Doors counted, not looped over: each distinct row of discrete codes once.

A door model sees a door only through its five discretised features (and, in
training, its two labels), so a table of doors is reduced to its distinct code
rows -- at most 405 feature combinations -- with each door's row and each
row's count; the model answers the rows and the answers are spread back.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from doorlog.door.data import ACTION_POINTS, ACTIONS
from doorlog.door.features import FEATURE_VALUES, FEATURES
from doorlog.door.supports import one_hot

TIE_TOLERANCE = 1e-12
"""Probabilities closer than this are a tie (the earlier class wins)."""


def distinct_rows(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(first row of each distinct row, each row's distinct row, counts), the
    distinct rows in order of first appearance (so EM meets the examples in the
    order of the doors)."""
    if not len(codes):
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    key = np.zeros(len(codes), dtype=np.int64)
    for column in codes.T:
        key = key * (int(column.max()) + 1) + column
    _, first, inverse, counts = np.unique(key, return_index=True, return_inverse=True,
                                          return_counts=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return first[order], rank[inverse.reshape(-1)], counts[order]


def label_codes(labels: Sequence[str | None], classes: tuple[str, ...]) -> np.ndarray:
    index = {c: i for i, c in enumerate(classes)}
    return np.array([index[label] for label in labels], dtype=np.int64)


def evidence(codes: np.ndarray) -> dict[str, bool]:
    """One-hot evidence of a row of feature codes (then, if present, label codes)."""
    vocabulary = [*FEATURE_VALUES.values(), ACTIONS, ACTION_POINTS]
    names = [*FEATURES, "action", "action_point"]
    row: dict[str, bool] = {}
    for name, values, code in zip(names, vocabulary, codes, strict=False):
        row |= one_hot(name, values, values[code])
    return row


def first_best(values: np.ndarray) -> np.ndarray:
    """Each row's largest value's column; the first of a tie (within TIE_TOLERANCE)."""
    if not len(values):
        return np.zeros(0, dtype=int)
    top = values.max(axis=1, keepdims=True)
    return np.argmax(values >= top - TIE_TOLERANCE, axis=1)
