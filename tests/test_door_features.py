"""The five features: measuring, every cut-point edge, thresholds files, ProbLog evidence."""

from __future__ import annotations

import json
import math
import pathlib
import re
from collections import Counter

import pytest
from hypothesis import given
from hypothesis import strategies as st

from doorlog.door.data import ACTION_POINTS, ACTIONS, Box, Door, UnknownLabel, load_doors
from doorlog.door.features import (
    FEATURE_VALUES,
    FEATURES,
    Thresholds,
    ThresholdsError,
    bin_value,
    discretise,
    measure,
)
from doorlog.door.supports import evidence_atoms

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT = Thresholds()


def door(door_box=(0, 0, 1000, 1000), handle_box=(100, 100, 120, 140), **labels) -> Door:
    return Door("t", Box(*map(float, door_box)), Box(*map(float, handle_box)), **labels)


def test_measure_is_relative_to_the_door_box():
    measured = measure(door((100, 200, 300, 600), (250, 380, 290, 400)))
    assert measured == {"aspect_ratio": 2.0, "rel_width": 0.2, "rel_height": 0.05,
                        "x_pos": 0.85, "y_pos": 0.475}


def test_feature_names_and_values_are_problog_atoms():
    assert FEATURES == ("aspect_ratio", "rel_width", "rel_height", "x_pos", "y_pos")
    for name, values in FEATURE_VALUES.items():
        assert re.fullmatch(r"[a-z][a-z_]*", name)
        assert all(re.fullmatch(r"[a-z][a-z_]*", value) for value in values)
    assert set(FEATURE_VALUES["aspect_ratio"]) == {
        "big_width", "small_width", "square", "small_height", "big_height"}


# -- every cut point: just below, exactly on, just above -------------------------------

EDGES = [
    ("aspect_ratio", 0.5, "big_height", "small_height", "small_height"),
    ("aspect_ratio", 0.8, "small_height", "square", "square"),
    ("aspect_ratio", 1.25, "square", "square", "small_width"),
    ("aspect_ratio", 2.0, "small_width", "small_width", "big_width"),
    ("rel_width", 0.12, "small", "medium", "medium"),
    ("rel_width", 0.3, "medium", "medium", "large"),
    ("rel_height", 0.1, "small", "medium", "medium"),
    ("rel_height", 0.3, "medium", "medium", "large"),
    ("x_pos", 1 / 3, "left_pos", "center_pos", "center_pos"),
    ("x_pos", 2 / 3, "center_pos", "center_pos", "right_pos"),
    ("y_pos", 1 / 3, "up_pos", "center_pos", "center_pos"),
    ("y_pos", 2 / 3, "center_pos", "center_pos", "down_pos"),
]


@pytest.mark.parametrize(("feature", "cut", "below", "on", "above"), EDGES)
def test_a_value_on_a_cut_goes_toward_the_middle(feature, cut, below, on, above):
    cuts, values = getattr(DEFAULT, feature), FEATURE_VALUES[feature]
    assert cut in cuts
    assert bin_value(math.nextafter(cut, -math.inf), cuts, values) == below
    assert bin_value(cut, cuts, values) == on
    assert bin_value(math.nextafter(cut, math.inf), cuts, values) == above


# Doors whose measured feature lands exactly on each cut point.
ON_CUT = [
    ("aspect_ratio", door(handle_box=(100, 100, 110, 120)), "small_height"),   # 0.5
    ("aspect_ratio", door(handle_box=(100, 100, 108, 110)), "square"),         # 0.8
    ("aspect_ratio", door(handle_box=(100, 100, 110, 108)), "square"),         # 1.25
    ("aspect_ratio", door(handle_box=(100, 100, 120, 110)), "small_width"),    # 2.0
    ("rel_width", door((0, 0, 100, 1000), (10, 500, 22, 520)), "medium"),      # 0.12
    ("rel_width", door((0, 0, 100, 1000), (10, 500, 40, 520)), "medium"),      # 0.3
    ("rel_height", door((0, 0, 1000, 100), (500, 10, 520, 20)), "medium"),     # 0.1
    ("rel_height", door((0, 0, 1000, 100), (500, 10, 520, 40)), "medium"),     # 0.3
    ("x_pos", door((30, 0, 330, 1000), (120, 500, 140, 520)), "center_pos"),   # 1/3
    ("x_pos", door((30, 0, 330, 1000), (220, 500, 240, 520)), "center_pos"),   # 2/3
    ("y_pos", door((0, 30, 1000, 330), (500, 120, 520, 140)), "center_pos"),   # 1/3
    ("y_pos", door((0, 30, 1000, 330), (500, 220, 520, 240)), "center_pos"),   # 2/3
]


@pytest.mark.parametrize(("feature", "the_door", "expected"), ON_CUT)
def test_doors_measured_exactly_on_a_cut(feature, the_door, expected):
    assert measure(the_door)[feature] in getattr(DEFAULT, feature)
    assert discretise(the_door)[feature] == expected


def test_discretise_a_typical_lever():
    lever = door((0, 0, 100, 200), (80, 90, 95, 100))
    assert discretise(lever) == {"aspect_ratio": "small_width", "rel_width": "medium",
                                 "rel_height": "small", "x_pos": "right_pos",
                                 "y_pos": "center_pos"}


@given(st.integers(1, 10_000), st.integers(1, 10_000))
def test_turning_a_box_mirrors_its_aspect_value(width, height):
    cuts, values = DEFAULT.aspect_ratio, FEATURE_VALUES["aspect_ratio"]
    wide = values.index(bin_value(width / height, cuts, values))
    tall = values.index(bin_value(height / width, cuts, values))
    assert wide == len(values) - 1 - tall


@given(st.sampled_from(FEATURES), st.floats(-10, 10), st.floats(-10, 10))
def test_bins_are_monotone(feature, a, b):
    cuts, values = getattr(DEFAULT, feature), FEATURE_VALUES[feature]
    low, high = sorted((a, b))
    assert values.index(bin_value(low, cuts, values)) <= values.index(
        bin_value(high, cuts, values))


# -- thresholds ------------------------------------------------------------------------


def test_thresholds_file_overrides_only_what_it_names(tmp_path):
    path = tmp_path / "cuts.json"
    path.write_text(json.dumps({"rel_width": [0.1, 0.25], "y_pos": [0.4, 0.6]}))
    thresholds = Thresholds.from_file(path)
    assert thresholds.rel_width == (0.1, 0.25)
    assert thresholds.y_pos == (0.4, 0.6)
    assert thresholds.aspect_ratio == DEFAULT.aspect_ratio
    assert Thresholds(**thresholds.to_dict()) == thresholds


@pytest.mark.parametrize(("content", "key", "fault"), [
    ({"rel_wdth": [0.1, 0.3]}, "rel_wdth", "unknown key"),
    ({"rel_width": [0.1]}, "rel_width", "expected 2 cut points"),
    ({"rel_width": 0.1}, "rel_width", "expected a list"),
    ({"rel_width": [0.1, "big"]}, "rel_width", "not a finite number"),
    ({"rel_width": [0.1, True]}, "rel_width", "not a finite number"),
    ({"aspect_ratio": [0.5, 0.8, 0.8, 2.0]}, "aspect_ratio", "not increasing"),
    ({"x_pos": [0.7, 0.3]}, "x_pos", "not increasing"),
    ({"rel_height": [0, 0.3]}, "rel_height", "must be positive"),
])
def test_bad_thresholds_file_names_file_and_key(tmp_path, content, key, fault):
    path = tmp_path / "cuts.json"
    path.write_text(json.dumps(content))
    with pytest.raises(ThresholdsError) as caught:
        Thresholds.from_file(path)
    message = str(caught.value)
    assert str(path) in message and repr(key) in message and fault in message


@pytest.mark.parametrize("text", ["{not json", "[0.1, 0.3]"])
def test_unreadable_thresholds_file(tmp_path, text):
    path = tmp_path / "cuts.json"
    path.write_text(text)
    with pytest.raises(ThresholdsError, match="cuts.json"):
        Thresholds.from_file(path)


def test_thresholds_are_checked_when_built_in_python_too():
    with pytest.raises(ThresholdsError, match="not increasing"):
        Thresholds(x_pos=(0.5, 0.5))


# -- evidence --------------------------------------------------------------------------


def test_evidence_is_one_hot_per_feature():
    atoms = evidence_atoms(door(handle_box=(100, 100, 110, 110)))
    assert len(atoms) == sum(map(len, FEATURE_VALUES.values())) == 17
    assert ("aspect_ratio(square)", True) in atoms
    assert ("aspect_ratio(big_width)", False) in atoms
    for feature in FEATURES:
        assert sum(value for atom, value in atoms if atom.startswith(feature + "(")) == 1


def test_evidence_with_labels_adds_both_label_sets():
    atoms = dict(evidence_atoms(door(action="in", action_point="center"), with_labels=True))
    assert len(atoms) == 17 + len(ACTIONS) + len(ACTION_POINTS) == 30
    assert [a for a in ACTIONS if atoms[f"action({a})"]] == ["in"]
    assert [p for p in ACTION_POINTS if atoms[f"action_point({p})"]] == ["center"]


def test_evidence_with_labels_needs_labels():
    with pytest.raises(UnknownLabel, match="action"):
        evidence_atoms(door(action_point="center"), with_labels=True)


def test_evidence_atoms_parse_as_problog():
    from doorlog import Program

    atoms = evidence_atoms(door(action="turncc", action_point="left"), with_labels=True)
    text = " ".join(f"0.5::{atom}." for atom, _ in atoms)
    text += " ".join(f" evidence({atom}, {str(value).lower()})." for atom, value in atoms[:3])
    text += " query(action(turncc))."
    assert Program.from_string(text).query() == {"action(turncc)": 0.5}


# -- the shipped data under the default thresholds -----------------------------------------


def test_readme_table_matches_the_shipped_data():
    doors = load_doors(ROOT / "data" / "doors.csv")
    counts = Counter((f, v) for d in doors for f, v in discretise(d).items())
    readme = (ROOT / "data" / "README.md").read_text(encoding="utf-8")
    table = {(f, v): int(n) for f, v, n in
             re.findall(r"^\| `(\w+)` \| `(\w+)` \| (\d+) \|", readme, re.MULTILINE)}
    assert len(table) == 17
    assert table == {(f, v): counts[(f, v)] for f, values in FEATURE_VALUES.items()
                     for v in values}
