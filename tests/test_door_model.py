"""The door theories' background rules, the remedies for impossible doors, and
how the model counts doors (the command line: test_door_cli.py; the
scikit-learn contract: test_door_estimator.py)."""

from __future__ import annotations

import pathlib
from dataclasses import replace

import numpy as np
import pytest

from doorlog.door.data import ACTIONS, Door, load_doors
from doorlog.door.features import discretise
from doorlog.door.model import DoorModel
from doorlog.door.remedies import make_possible, smooth, soft_rule_counts
from doorlog.door.theories import TheoryNotFound, theory_path
from doorlog.errors import DoorlogError
from doorlog.lfi.parameters import find_parameters, learnt_text
from doorlog.program import Program

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "doors.csv"
DOORS = load_doors(DATA)
BY_ID = {door.id: door for door in DOORS}


def start_model(theory: str, tmp_path: pathlib.Path) -> DoorModel:
    """The theory with its EM start values as a model: its hard rules hold for
    any parameter values, so they are tested without learning."""
    path = theory_path(theory)
    parameters, _ = find_parameters(Program.from_file(path).db, seed=3)
    model_file = tmp_path / f"{theory}_start.pl"
    model_file.write_text(learnt_text(path.read_text(), list(parameters.values())))
    return DoorModel.from_file(model_file)


def first_door(**features: str) -> Door:
    """The first door of the data set whose discretised features are these."""
    return next(d for d in DOORS
                if all(discretise(d)[k] == v for k, v in features.items()))


@pytest.fixture(scope="module")
def learnt_door() -> DoorModel:
    return DoorModel("door").fit(DOORS)


# --- theories by name ---------------------------------------------------------

def test_shipped_theories_are_found_by_name_and_by_repo_path():
    assert theory_path("door").name == "door.pl"
    assert theory_path("theories/door_paper.pl").read_text().startswith("% door_paper.pl")
    with pytest.raises(TheoryNotFound):
        theory_path("no_such_theory")


# --- the paper's hard rules ---------------------------------------------------

def test_paper_square_handle_gets_only_turning_actions(tmp_path):
    knob = first_door(aspect_ratio="square", rel_width="medium", rel_height="small",
                      x_pos="left_pos")
    prediction = start_model("door_paper", tmp_path).predict_doors([knob])[0]
    assert prediction.unobserved == ()
    mass = prediction.action_probabilities
    assert mass["turnc"] + mass["turncc"] == pytest.approx(1.0)
    assert all(mass[a] == 0.0 for a in ACTIONS if a not in ("turnc", "turncc"))


def test_paper_large_handle_gets_only_push_or_pull(tmp_path):
    bar = first_door(aspect_ratio="big_height", rel_height="large")
    mass = start_model("door_paper", tmp_path).predict_doors([bar])[0].action_probabilities
    assert mass["in"] + mass["out"] == pytest.approx(1.0)


@pytest.mark.parametrize("features", [{"x_pos": "center_pos", "aspect_ratio": "small_width"},
                                      {"aspect_ratio": "square", "x_pos": "left_pos"},
                                      {"aspect_ratio": "big_height", "rel_height": "large"}])
def test_paper_centre_rules_put_the_point_at_the_centre(tmp_path, features):
    door = first_door(**features)
    prediction = start_model("door_paper", tmp_path).predict_doors([door])[0]
    assert prediction.point_probabilities["center"] == pytest.approx(1.0)


def test_paper_contradicting_test_door_is_answered_with_features_unobserved(tmp_path):
    # square (only knobs) and large (only push/pull): no action explains both
    door = first_door(aspect_ratio="square", rel_width="large")
    prediction = start_model("door_paper", tmp_path).predict_doors([door])[0]
    assert prediction.unobserved == ("aspect_ratio",)
    assert sum(prediction.action_probabilities.values()) == pytest.approx(1.0)


def test_paper_contradicting_training_door_is_learnt_with_features_unobserved():
    square_lever = first_door(aspect_ratio="square", x_pos="left_pos", rel_width="medium")
    assert square_lever.action == "down"
    others = [d for d in DOORS if d.action in ("out", "turncc")][:6]
    model = DoorModel("door_paper").fit([square_lever, *others])
    assert model.summary_.repaired == {square_lever.id: ("aspect_ratio",)}
    assert model.weights_["aspect_ratio(small_height) :- action(down)"] > 0


class _NeedsUnobserved:
    """A stand-in batch: a row is possible once all of ``blocking`` are unobserved."""

    def __init__(self, *blocking: str):
        self.blocking = blocking
        self.rows_asked = 0

    def probabilities(self, rows):
        self.rows_asked += len(rows)
        return np.array([[np.nan] if any(row.get(f"{name}(v)") is not None
                                         for name in self.blocking) else [1.0]
                         for row in rows])


@pytest.mark.parametrize("blocking, dropped", [
    (("rel_width",), ("rel_width",)),
    (("y_pos", "aspect_ratio"), ("aspect_ratio", "y_pos")),
])
def test_make_possible_drops_the_fewest_features_first_in_feature_order(blocking, dropped):
    row = {f"{name}(v)": True for name in
           ("aspect_ratio", "rel_width", "rel_height", "x_pos", "y_pos")}
    batch = _NeedsUnobserved(*blocking)
    rows, features, answers = make_possible(batch, [row, {}])
    assert features == [dropped, ()] and answers.tolist() == [[1.0], [1.0]]
    assert all(rows[0][f"{name}(v)"] is None for name in dropped)
    # only the sets up to the size needed are evaluated (5 singles, then 10 pairs)
    assert batch.rows_asked == 2 + 5 + (10 if len(dropped) == 2 else 0)


def test_make_possible_names_a_row_that_no_unobserving_rescues():
    class Never:
        def probabilities(self, rows):
            return np.full((len(rows), 1), np.nan)

    with pytest.raises(DoorlogError, match=r"rows\[0\] is impossible"):
        make_possible(Never(), [{"x_pos(v)": True}])


# --- door.pl's soft rules -----------------------------------------------------

def test_door_never_finds_a_door_impossible(learnt_door):
    predictions = learnt_door.predict_doors(DOORS)
    assert all(p.unobserved == () for p in predictions)
    assert not any(learnt_door.impossible_unsmoothed(DOORS))


def test_door_square_lever_stays_a_lever_where_the_data_says_so(learnt_door):
    # "square => knob" is soft: 15 square levers outweigh its imaginary door
    weights = learnt_door.weights_
    assert (weights["aspect_ratio(square) :- kind(lever)"]
            > weights["aspect_ratio(square) :- kind(knob)"])
    lever = first_door(aspect_ratio="square", rel_width="medium", x_pos="left_pos")
    assert learnt_door.predict([lever]).tolist() == [["down", "right"]]


def test_door_soft_rule_decides_where_there_is_no_data():
    # no push door in training: "large => push/pull" alone makes large likelier
    train = [d for d in DOORS if d.action != "in"]
    weights = DoorModel("door").fit(train).weights_
    assert (weights["rel_width(large) :- kind(push)"]
            > weights["rel_width(small) :- kind(push)"])
    # no slide door in the middle of a door: its direction CPT stays uniform
    assert weights["action(left) :- kind(slide), x_pos(center_pos)"] == pytest.approx(0.5)


def test_door_shares_appearance_between_directions(learnt_door):
    left_knob = first_door(aspect_ratio="small_height", rel_width="small", x_pos="left_pos")
    right_knob = first_door(aspect_ratio="small_height", rel_width="small", x_pos="right_pos")
    assert learnt_door.predict([left_knob, right_knob])[:, 0].tolist() == ["turncc", "turnc"]


# --- smoothing ------------------------------------------------------------------

def test_laplace_smoothing_adds_one_door_per_head():
    program = Program.from_string("t(_)::c(a); t(_)::c(b); t(_)::c(z).\n"
                                  "t(_)::f :- c(a).\npseudo_count(c(b), true, 2).")
    parameters, disjunctions = find_parameters(program.db)
    learnt = {"c(a)": 0.75, "c(b)": 0.25, "c(z)": 0.0, "f :- c(a)": 1.0}
    for p in parameters.values():
        p.value = learnt[p.name]
    support = {p.clause.index: (8.0 if p.name != "f :- c(a)" else 6.0)
               for p in parameters.values()}
    smoothed = {p.name: p.value for p in smooth(list(parameters.values()), disjunctions,
                                                support, 1.0, soft_rule_counts(program))}
    assert smoothed["c(a)"] == pytest.approx((6 + 1) / (8 + 3 + 2))
    assert smoothed["c(b)"] == pytest.approx((2 + 1 + 2) / (8 + 3 + 2))
    assert smoothed["c(z)"] == pytest.approx(1 / 13)
    assert smoothed["f :- c(a)"] == pytest.approx((6 + 1) / (6 + 2))


def test_unseen_feature_value_is_rescued_by_smoothing():
    up = next(d for d in DOORS if discretise(d)["y_pos"] == "up_pos")
    model = DoorModel("door_paper").fit([d for d in DOORS if d.action in ("out", "turncc")])
    assert model.impossible_unsmoothed([up]) == [True]
    prediction = model.predict_doors([up])[0]
    assert np.isfinite(list(prediction.action_probabilities.values())).all()


# --- the estimator API ------------------------------------------------------------

def test_estimator_accepts_dicts_and_gives_probability_arrays(learnt_door):
    rows = [{"id": "a", "door_xmin": 0, "door_ymin": 0, "door_xmax": 100, "door_ymax": 220,
             "handle_xmin": 80, "handle_ymin": 100, "handle_xmax": 92, "handle_ymax": 112}]
    actions, points = learnt_door.predict_proba(rows)
    assert actions.shape == (1, 8) and points.shape == (1, 5)
    assert actions.sum() == pytest.approx(1.0) and points.sum() == pytest.approx(1.0)


def test_estimator_accepts_a_dataframe():
    pandas = pytest.importorskip("pandas")
    frame = pandas.read_csv(DATA)
    model = DoorModel("door").fit(frame.iloc[:30])
    assert len(model.predict(frame.iloc[30:])) == 30


# --- doors are counted ------------------------------------------------------------

def copies(doors: list[Door], times: int) -> list[Door]:
    return [replace(d, id=f"{d.id}-{k}") for k in range(times) for d in doors]


def test_fit_counts_each_distinct_door_once_and_order_does_not_matter():
    distinct = {(tuple(discretise(d).values()), d.action, d.action_point) for d in DOORS}
    model = DoorModel("door").fit(copies(DOORS, 3))
    assert (model.summary_.doors, model.summary_.distinct) == (180, len(distinct))
    shuffled = DoorModel("door").fit(copies(list(reversed(DOORS)), 3))
    assert shuffled.weights_ == pytest.approx(model.weights_, abs=1e-14)


def test_prediction_is_per_door_whatever_the_repeats(learnt_door):
    once = [p.to_dict() for p in learnt_door.predict_doors(DOORS[:10])]
    twice = [p.to_dict() for p in learnt_door.predict_doors(copies(DOORS[:10], 2))]
    assert [p | {"id": p["id"][:-2]} for p in twice] == once * 2
