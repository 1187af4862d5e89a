"""Door inputs of every odd kind get a DataError or an answer, never a crash.

Hypothesis draws the eight coordinates from numbers across the whole float
range (tiny, huge, negative, NaN, infinite), text, None and booleans; a row
either loads or is rejected with a DataError naming it, and a door that loads
gets finite probabilities that sum to 1.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from doorlog.door.data import BOX_COLUMNS, BadBox, DataError, doors_from_rows, load_doors
from doorlog.door.model import DoorModel

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "doors.csv"

CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e-300, max_value=1e-300),
    st.integers(min_value=-10**20, max_value=10**20),
    st.sampled_from(["", " ", "nan", "1e309", "-0", "12", " 7.5 ", "0x10", "1_000", "abc"]),
    st.none(), st.booleans())

SIZES = st.floats(min_value=1e-6, max_value=1e7)
SHARES = st.floats(min_value=0.0, max_value=1.0)


@st.composite
def door_boxes(draw) -> tuple[float, ...]:
    """A door box of any scale and a handle box drawn inside it."""
    x, y = draw(st.floats(-1e6, 1e6)), draw(st.floats(-1e6, 1e6))
    width, height = draw(SIZES), draw(SIZES)
    fx = sorted(draw(st.tuples(SHARES, SHARES)))
    fy = sorted(draw(st.tuples(SHARES, SHARES)))
    return (x, y, x + width, y + height, x + fx[0] * width, y + fy[0] * height,
            x + fx[1] * width, y + fy[1] * height)


@pytest.fixture(scope="module")
def model() -> DoorModel:
    return DoorModel().fit(load_doors(DATA))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(CELLS, min_size=8, max_size=8))
def test_any_coordinates_load_or_are_a_data_error(cells):
    try:
        (door,) = doors_from_rows([dict(zip(BOX_COLUMNS, cells, strict=True))],
                                  require_labels=False)
    except DataError as error:
        assert str(error).startswith("rows[0]")
        return
    for box in (door.door, door.handle):
        assert math.isfinite(box.width) and box.width > 0 and box.height > 0


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(door_boxes())
def test_a_door_that_loads_gets_finite_probabilities(model, values):
    row = dict(zip(BOX_COLUMNS, values, strict=True))
    try:
        doors = doors_from_rows([row], require_labels=False)
    except BadBox:  # a handle box too thin to measure, or an empty one
        return
    actions, points = model.predict_proba(doors)
    assert np.isfinite(actions).all() and np.isfinite(points).all()
    assert actions.sum() == pytest.approx(1) and points.sum() == pytest.approx(1)
