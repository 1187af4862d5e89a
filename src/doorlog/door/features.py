"""The paper's five features of a door, measured from its two boxes and discretised.

Measured (``measure``): handle width / height, handle width / door width,
handle height / door height, and the handle centre's x and y relative to the
door box (0 = left / top edge, 1 = right / bottom edge; image y grows
downward).  Discretised (``discretise``) by the cut points of one
:class:`Thresholds`, into values that are ProbLog atoms, under predicate names
that are ProbLog names too: ``aspect_ratio(square)``, ``x_pos(left_pos)``, ...

A value exactly on a cut point goes to the side nearer the middle value
(``square``, ``medium``, ``center_pos``): the middle bin is closed, the outer
ones open.  So with the default reciprocal aspect cuts a box and the same box
turned by 90 degrees get mirrored values.
"""

from __future__ import annotations

import json
import math
import pathlib
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from types import MappingProxyType

import numpy as np

from doorlog.door.data import ACTION_POINTS, ACTIONS, Door
from doorlog.errors import DoorlogError

FEATURE_VALUES: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "aspect_ratio": ("big_height", "small_height", "square", "small_width", "big_width"),
    "rel_width": ("small", "medium", "large"),
    "rel_height": ("small", "medium", "large"),
    "x_pos": ("left_pos", "center_pos", "right_pos"),
    "y_pos": ("up_pos", "center_pos", "down_pos"),
})
"""Each feature's values in increasing order of the measured number, so that the
cut points in :class:`Thresholds` sit between consecutive values."""

FEATURES: tuple[str, ...] = tuple(FEATURE_VALUES)

__all__ = ["ACTIONS", "ACTION_POINTS", "FEATURES", "FEATURE_VALUES", "Thresholds",
           "ThresholdsError", "bin_codes", "bin_value", "discretise",
           "feature_codes", "measure", "measure_boxes"]


class ThresholdsError(DoorlogError):
    """A thresholds file or value that cannot be used (file and key named)."""


@dataclass(frozen=True)
class Thresholds:
    """The cut points of every feature, increasing, one fewer than its values.

    The defaults, and why (physical sizes first, then checked against the 60
    doors of ``data/doors.csv``; its README tabulates the resulting values):

    - ``aspect_ratio`` 0.5 / 0.8 / 1.25 / 2.0: ``square`` is a box within 25%
      of square, ``big_*`` one side at least twice the other.  The cuts are
      reciprocal pairs (0.8 = 1/1.25), so a box turned by 90 degrees gets the
      mirrored value.  0.5 is where grips part from knobs and levers: 11 of 13
      pull bars are below it (median 0.31), no lever is (levers 0.51-2.7,
      median 1.1) and 2 of 15 knobs (median 0.68).
    - ``rel_width`` 0.12 / 0.3: a knob with its rose is 6-10 cm of an
      80-90 cm door (up to ~0.12), a lever 12-15 cm: 7 of 15 knobs but only
      1 of 30 levers are ``small``.  ``large``, a third of the door or more, is
      a push bar, a horizontal pull, or a close-up whose door box is only the
      visible part of the door.
    - ``rel_height`` 0.1 / 0.3: knobs and levers are well under a tenth of a
      2 m door (33 of 45 are ``small``); pull handles are 20-60 cm, ``medium``
      (median 0.17); ``large`` is a bar of 60 cm or more.
    - ``x_pos`` and ``y_pos`` 1/3 / 2/3: the door in thirds.  50 of the 60
      handles sit beside a jamb (x < 0.3 or > 0.7), so the middle third holds
      the others; vertically 48 are in the middle third, as doors are built.
    """

    aspect_ratio: tuple[float, ...] = (0.5, 0.8, 1.25, 2.0)
    rel_width: tuple[float, ...] = (0.12, 0.3)
    rel_height: tuple[float, ...] = (0.1, 0.3)
    x_pos: tuple[float, ...] = (1 / 3, 2 / 3)
    y_pos: tuple[float, ...] = (1 / 3, 2 / 3)

    def __post_init__(self) -> None:
        for name in FEATURES:
            object.__setattr__(self, name, _checked_cuts(name, getattr(self, name)))

    @classmethod
    def from_file(cls, path: str | pathlib.Path) -> Thresholds:
        """Read a JSON object ``{"feature": [cut, ...], ...}``; absent features keep
        their defaults, so a file need only name what it changes."""
        path = pathlib.Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
            raise ThresholdsError(f"{path}: cannot read thresholds: {error}") from None
        if not isinstance(data, dict):
            raise ThresholdsError(f"{path}: thresholds must be a JSON object of cut lists")
        for key in data:
            if key not in FEATURE_VALUES:
                raise ThresholdsError(
                    f"{path}: unknown key {key!r} (known: {', '.join(FEATURES)})")
        try:
            return cls(**{key: _as_tuple(key, value) for key, value in data.items()})
        except ThresholdsError as error:
            raise ThresholdsError(f"{path}: {error.base_message}") from None

    def to_dict(self) -> dict[str, list[float]]:
        """The cut points as plain lists (what ``from_file`` reads, as JSON)."""
        return {name: list(cuts) for name, cuts in asdict(self).items()}


def _as_tuple(key: str, value: object) -> tuple:
    if not isinstance(value, list):
        raise ThresholdsError(f"key {key!r}: expected a list of numbers, got {value!r}")
    return tuple(value)


def _checked_cuts(name: str, cuts: object) -> tuple[float, ...]:
    expected = len(FEATURE_VALUES[name]) - 1
    if not isinstance(cuts, tuple | list) or len(cuts) != expected:
        raise ThresholdsError(f"key {name!r}: expected {expected} cut points, got {cuts!r}")
    for cut in cuts:
        if isinstance(cut, bool) or not isinstance(cut, int | float) or not math.isfinite(cut):
            raise ThresholdsError(f"key {name!r}: cut point {cut!r} is not a finite number")
    if any(low >= high for low, high in zip(cuts, cuts[1:], strict=False)):
        raise ThresholdsError(f"key {name!r}: cut points {list(cuts)} are not increasing")
    if name not in ("x_pos", "y_pos") and cuts[0] <= 0:
        raise ThresholdsError(f"key {name!r}: a ratio's cut points must be positive")
    return tuple(float(cut) for cut in cuts)


def measure(door: Door) -> dict[str, float]:
    """The five features as numbers, keyed by feature name."""
    return {name: float(values[0]) for name, values in measure_boxes(_boxes(door)).items()}


def measure_boxes(boxes: np.ndarray) -> dict[str, np.ndarray]:
    """:func:`measure` for an ``(n, 8)`` array of boxes (``BOX_COLUMNS`` order)."""
    dxmin, dymin, dxmax, dymax, hxmin, hymin, hxmax, hymax = np.asarray(boxes, dtype=float).T
    door_width, door_height = dxmax - dxmin, dymax - dymin
    width, height = hxmax - hxmin, hymax - hymin
    return {
        "aspect_ratio": width / height,
        "rel_width": width / door_width,
        "rel_height": height / door_height,
        "x_pos": ((hxmin + hxmax) / 2 - dxmin) / door_width,
        "y_pos": ((hymin + hymax) / 2 - dymin) / door_height,
    }


def bin_codes(values: np.ndarray, cuts: tuple[float, ...]) -> np.ndarray:
    """Each value's bin (0 = lowest); a number exactly on a cut goes toward the
    middle bin: the lower cuts count as passed when reached, the upper ones only
    when exceeded."""
    cuts_array = np.asarray(cuts, dtype=float)
    middle = (len(cuts_array) + 1) // 2
    lower = np.searchsorted(cuts_array[:middle], values, side="right")
    upper = np.searchsorted(cuts_array[middle:], values, side="left")
    return np.where(lower < middle, lower, middle + upper)


def bin_value(value: float, cuts: tuple[float, ...], values: tuple[str, ...]) -> str:
    """The value's bin; a number exactly on a cut goes toward the middle bin."""
    return values[int(bin_codes(np.array([value]), cuts)[0])]


def feature_codes(boxes: np.ndarray, thresholds: Thresholds | None = None) -> np.ndarray:
    """``(n, 5)``: each door's value of each feature, as its index in
    ``FEATURE_VALUES[feature]`` (columns in ``FEATURES`` order)."""
    thresholds = thresholds or Thresholds()
    measured = measure_boxes(boxes)
    if not len(measured["x_pos"]):
        return np.zeros((0, len(FEATURES)), dtype=np.int64)
    return np.column_stack([bin_codes(measured[name], getattr(thresholds, name))
                            for name in FEATURES])


def discretise(door: Door, thresholds: Thresholds | None = None) -> dict[str, str]:
    """Feature name -> discrete value, e.g. ``{"aspect_ratio": "square", ...}``."""
    codes = feature_codes(_boxes(door), thresholds)[0]
    return {name: FEATURE_VALUES[name][code] for name, code in zip(FEATURES, codes,
                                                                   strict=True)}


def _boxes(door: Door) -> np.ndarray:
    d, h = door.door, door.handle
    return np.array([[d.xmin, d.ymin, d.xmax, d.ymax, h.xmin, h.ymin, h.xmax, h.ymax]])
