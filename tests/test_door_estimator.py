"""DoorModel as a scikit-learn estimator, tested with scikit-learn itself.

scikit-learn and pandas are in the test extra, not run-time dependencies; the
tests skip without them.  Which of ``sklearn.utils.estimator_checks`` apply is
decided in ``test_estimator_checks_that_apply`` (the others feed random
numeric data and integer labels, which a door model rejects by design: its
inputs are boxes that must be boxes, its labels the paper's two label sets).
"""

from __future__ import annotations

import pathlib
import pickle
import warnings

import numpy as np
import pytest

sklearn = pytest.importorskip("sklearn")
pandas = pytest.importorskip("pandas")

from sklearn.base import clone  # noqa: E402
from sklearn.exceptions import NotFittedError  # noqa: E402
from sklearn.model_selection import GridSearchCV, KFold, cross_val_score  # noqa: E402
from sklearn.pipeline import Pipeline  # noqa: E402
from sklearn.preprocessing import FunctionTransformer  # noqa: E402
from sklearn.utils import estimator_checks  # noqa: E402

from doorlog.door.data import ACTION_POINTS, ACTIONS, BOX_COLUMNS, DataError, load_doors  # noqa: E402
from doorlog.door.estimator import InvalidParameter  # noqa: E402
from doorlog.door.features import Thresholds  # noqa: E402
from doorlog.door.model import DoorModel  # noqa: E402
from doorlog.errors import DoorlogError  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "doors.csv"
FRAME = pandas.read_csv(DATA)
X = FRAME[list(BOX_COLUMNS)].to_numpy(dtype=float)
Y = FRAME[["action", "action_point"]].to_numpy(dtype=object)


@pytest.fixture(scope="module")
def fitted() -> DoorModel:
    return DoorModel().fit(X[:40], Y[:40])


# --- parameters -------------------------------------------------------------------

def test_init_stores_its_arguments_unchanged_and_nothing_else():
    thresholds = Thresholds(x_pos=(0.3, 0.7))
    model = DoorModel("door_paper", thresholds=thresholds, pseudo_count=2.0)
    assert model.thresholds is thresholds
    assert vars(model) == model.get_params()
    assert model.get_params() == {"theory": "door_paper", "thresholds": thresholds,
                                  "pseudo_count": 2.0, "max_iter": 1000,
                                  "min_improvement": 1e-10, "seed": 0, "knowledge": "ddnnf",
                                  "theories": None, "box_sigma": None}


def test_bad_arguments_are_accepted_by_init_and_rejected_by_fit():
    model = DoorModel(pseudo_count=-1)
    with pytest.raises(InvalidParameter, match="pseudo_count"):
        model.fit(X, Y)
    for bad in ({"max_iter": 1.5}, {"knowledge": "sdd"}, {"seed": "zero"},
                {"min_improvement": float("nan")}, {"theory": 3}, {"thresholds": 0.5},
                {"box_sigma": -0.1}, {"box_sigma": "3 pixels"}):
        with pytest.raises(ValueError):
            DoorModel(**bad).fit(X, Y)


def test_set_params_sets_and_rejects_unknown_names():
    model = DoorModel()
    assert model.set_params(pseudo_count=3.0, theory="door_paper") is model
    assert (model.pseudo_count, model.theory) == (3.0, "door_paper")
    with pytest.raises(InvalidParameter, match="Invalid parameter 'alpha'"):
        model.set_params(alpha=1)


def test_repr_shows_the_arguments_that_differ_from_the_defaults():
    assert repr(DoorModel()) == "DoorModel()"
    assert repr(DoorModel("door_paper", pseudo_count=2.0)) == \
        "DoorModel(theory='door_paper', pseudo_count=2.0)"


def test_clone_gives_an_unfitted_copy_with_the_same_arguments(fitted):
    copy = clone(fitted)
    assert copy.get_params() == fitted.get_params()
    assert not hasattr(copy, "classes_")


# --- fitted attributes, prediction shapes ------------------------------------------

def test_fitted_attributes_end_in_an_underscore(fitted):
    assert [list(c) for c in fitted.classes_] == [sorted(ACTIONS), sorted(ACTION_POINTS)]
    assert fitted.n_features_in_ == 8 and not hasattr(fitted, "feature_names_in_")
    assert fitted.n_iter_ == 2 and fitted.summary_.doors == 40
    assert "t(_)" not in fitted.program_text_ and fitted.weights_


def test_predict_before_fit_raises_sklearns_not_fitted_error():
    for method in (DoorModel().predict, DoorModel().predict_proba, DoorModel().score):
        with pytest.raises(NotFittedError):
            method(X[:2], Y[:2]) if method.__name__ == "score" else method(X[:2])
    assert issubclass(NotFittedError, ValueError) and issubclass(NotFittedError, AttributeError)


def test_predict_is_an_array_of_label_pairs_accuracy_score_takes(fitted):
    from sklearn.metrics import accuracy_score

    predicted = fitted.predict(X[40:])
    assert predicted.shape == (20, 2)
    assert set(predicted[:, 0]) <= set(ACTIONS) and set(predicted[:, 1]) <= set(ACTION_POINTS)
    accuracy = accuracy_score(Y[40:, 0], predicted[:, 0])
    assert accuracy == pytest.approx(fitted.score_tasks(X[40:], Y[40:])["action"])


def test_predict_proba_columns_follow_classes_and_fit_log_loss(fitted):
    from sklearn.metrics import log_loss

    actions, points = fitted.predict_proba(X[40:])
    assert actions.shape == (20, 8) and points.shape == (20, 5)
    assert np.allclose(actions.sum(axis=1), 1) and np.allclose(points.sum(axis=1), 1)
    # the argmax in classes_ order is predict's action (ties go to the paper's order,
    # so compare where the top probability is unique)
    top = actions.max(axis=1)
    unique = (np.isclose(actions, top[:, None], atol=1e-12).sum(axis=1) == 1)
    assert (fitted.classes_[0][actions.argmax(axis=1)][unique]
            == fitted.predict(X[40:])[unique, 0]).all()
    assert np.isfinite(log_loss(Y[40:, 0], actions, labels=fitted.classes_[0]))


def test_marginal_point_probabilities_sum_the_action_out(fitted):
    """P(point | f) = sum over actions a of P(a | f) P(point | f, a), each term
    asked of the model's own circuit with the action observed."""
    from doorlog.door.counting import evidence
    from doorlog.door.features import feature_codes
    from doorlog.door.supports import ACTION_ATOMS

    door = X[45:46]
    _, marginal = fitted.predict_proba(door)
    actions, given = fitted.predict_proba(door, point="given_action")
    batch = fitted._predictor()
    observed = evidence(feature_codes(door, fitted.thresholds_)[0])
    total = np.zeros(len(ACTION_POINTS))
    for i, atom in enumerate(ACTION_ATOMS):
        p_action = fitted.answer(door).action_proba[0, i]
        if p_action > 0:
            row = observed | {a: a == atom for a in ACTION_ATOMS}
            total += p_action * batch.probabilities([row])[0, len(ACTIONS):]
    order = sorted(range(len(ACTION_POINTS)), key=ACTION_POINTS.__getitem__)
    assert marginal[0] == pytest.approx(total[order])
    best = fitted.predict(door)[0, 1]
    assert fitted.classes_[1][given[0].argmax()] == best


def test_score_is_the_mean_of_the_two_tasks_accuracies(fitted):
    tasks = fitted.score_tasks(X[40:], Y[40:])
    assert fitted.score(X[40:], Y[40:]) == pytest.approx((tasks["action"]
                                                          + tasks["action_point"]) / 2)
    predicted = fitted.predict(X[40:])
    assert tasks["action_point"] == pytest.approx(np.mean(predicted[:, 1] == Y[40:, 1]))


# --- the forms of X and y ------------------------------------------------------------

def test_arrays_dataframes_and_rows_give_the_same_model():
    frame_x, frame_y = FRAME[list(BOX_COLUMNS)], FRAME[["action", "action_point"]]
    by_array = DoorModel().fit(X, Y).weights_
    assert DoorModel().fit(frame_x, frame_y).weights_ == by_array
    assert DoorModel().fit(FRAME).weights_ == by_array           # labels inside the rows
    assert DoorModel().fit(load_doors(DATA)).weights_ == by_array
    assert DoorModel().fit(X.tolist(), Y.tolist()).weights_ == by_array


def test_a_dataframe_gives_feature_names_and_is_predicted_by_name():
    model = DoorModel().fit(FRAME[list(BOX_COLUMNS)], FRAME[["action", "action_point"]])
    assert list(model.feature_names_in_) == list(BOX_COLUMNS) and model.n_features_in_ == 8
    shuffled = FRAME[list(reversed(BOX_COLUMNS))]
    assert (model.predict(shuffled) == model.predict(X)).all()


def test_errors_name_the_row_as_the_user_knows_it():
    frame = FRAME.set_index("id")
    frame.loc["dd005", "door_xmax"] = frame.loc["dd005", "door_xmin"]
    with pytest.raises(DataError, match=r"^X.loc\['dd005'\], column door_xmin: "):
        DoorModel().fit(frame)
    bad_x = X.copy()
    bad_x[3, 2] = np.nan
    with pytest.raises(DataError, match=r"^X\[3, 2\] \(door_xmax\): "):
        DoorModel().fit(bad_x, Y)
    bad_y = Y.copy()
    bad_y[7, 0] = "push"
    with pytest.raises(DataError, match=r"^y\[7, 0\] \(action\): 'push' is not one of"):
        DoorModel().fit(X, bad_y)
    with pytest.raises(DataError, match=r"X must have shape \(n, 8\)"):
        DoorModel().fit(X[:, :5], Y)
    with pytest.raises(DataError, match="X has 60 rows but y has 59"):
        DoorModel().fit(X, Y[1:])


def test_errors_of_the_door_model_are_doorlog_errors():
    for call in (lambda: DoorModel().fit(X[:0], Y[:0]),
                 lambda: DoorModel(theory="no_such").fit(X, Y),
                 lambda: DoorModel().fit(X, Y).predict_proba(X, point="joint")):
        with pytest.raises(DoorlogError):
            call()


# --- scikit-learn's tools --------------------------------------------------------------

def test_cross_val_score_with_kfold_fits_a_clone_per_fold():
    scores = cross_val_score(DoorModel(), X, Y, cv=KFold(5, shuffle=True, random_state=0))
    assert scores.shape == (5,) and ((scores >= 0) & (scores <= 1)).all()
    folds = KFold(5, shuffle=True, random_state=0).split(X)
    by_hand = [DoorModel().fit(X[train], Y[train]).score(X[test], Y[test])
               for train, test in folds]
    assert scores.tolist() == pytest.approx(by_hand)


def test_grid_search_over_pseudo_count_and_theory():
    # door_paper's EM needs 905 iterations on one of these folds; 30 keep the test short
    search = GridSearchCV(DoorModel(max_iter=30), {"pseudo_count": [0.5, 1.0],
                                        "theory": ["door", "door_paper"]},
                          cv=KFold(3, shuffle=True, random_state=1))
    search.fit(X, Y)
    assert search.best_params_["theory"] in ("door", "door_paper")
    assert len(search.cv_results_["mean_test_score"]) == 4
    assert search.best_estimator_.predict(X[:3]).shape == (3, 2)


def test_a_pipeline_that_normalises_the_boxes_predicts_as_the_pixels_do():
    """The features are ratios of sides, so boxes in fractions of the image give
    the same model as boxes in pixels."""
    to_fractions = FunctionTransformer(lambda boxes: np.asarray(boxes) / 5000.0)
    pipeline = Pipeline([("scale", to_fractions), ("model", DoorModel())]).fit(X[:40], Y[:40])
    plain = DoorModel().fit(X[:40], Y[:40])
    assert (pipeline.predict(X[40:]) == plain.predict(X[40:])).all()
    assert pipeline.score(X[40:], Y[40:]) == pytest.approx(plain.score(X[40:], Y[40:]))


def test_pickling_keeps_the_model_and_rebuilds_its_circuits(fitted):
    restored = pickle.loads(pickle.dumps(fitted))
    assert restored.program_text_ == fitted.program_text_
    assert (restored.predict(X) == fitted.predict(X)).all()
    for ours, theirs in zip(restored.predict_proba(X), fitted.predict_proba(X), strict=True):
        assert np.allclose(ours, theirs, atol=1e-12)
    assert pickle.loads(pickle.dumps(DoorModel("door_paper"))).theory == "door_paper"


def test_estimator_checks_that_apply():
    """The checks of sklearn.utils.estimator_checks that test the API contract on
    any estimator.  Not applicable, because they fit random numeric data with
    integer or float labels (which a door model rejects: X must be boxes, each
    xmin below its xmax with the handle inside the door, and y the paper's
    label names): check_estimators_dtypes, check_fit_score_takes_y,
    check_estimators_fit_returns_self, check_estimators_overwrite_params,
    check_dont_overwrite_parameters, check_n_features_in_after_fitting,
    check_fit_idempotent, check_fit_check_is_fitted, check_estimators_pickle,
    check_dict_unchanged, check_classifiers_* and the sparse, NaN, 1-D and
    readonly-memmap checks.  What they test is tested above with door data:
    fit returns self, refitting gives the same model, pickling, the fitted
    attributes, prediction shapes.  check_estimators_unfitted applies (it calls
    predict before fit, which raises before looking at X)."""
    applicable = [estimator_checks.check_estimator_cloneable,
                  estimator_checks.check_estimator_repr,
                  estimator_checks.check_no_attributes_set_in_init,
                  estimator_checks.check_parameters_default_constructible,
                  estimator_checks.check_get_params_invariance,
                  estimator_checks.check_set_params,
                  estimator_checks.check_do_not_raise_errors_in_init_or_set_params,
                  estimator_checks.check_estimators_unfitted,
                  estimator_checks.check_valid_tag_types,
                  estimator_checks.check_estimator_tags_renamed,
                  estimator_checks.check_mixin_order]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for check in applicable:
            check("DoorModel", DoorModel())


def test_fit_returns_self_and_refitting_gives_the_same_model():
    model = DoorModel()
    assert model.fit(X[:30], Y[:30]) is model
    first = model.program_text_
    assert model.fit(X[30:], Y[30:]).program_text_ != first
    assert model.fit(X[:30], Y[:30]).program_text_ == first


def test_tags_describe_a_multi_output_classifier():
    from sklearn.base import is_classifier
    from sklearn.utils import get_tags

    tags = get_tags(DoorModel())
    assert is_classifier(DoorModel())
    assert tags.target_tags.multi_output and not tags.target_tags.single_output
