"""Uncertain detections: the noise model, virtual evidence, learning under noise."""

from __future__ import annotations

import itertools
import pathlib

import numpy as np
import pytest

from doorlog.batch import BatchQuery
from doorlog.door.data import ACTIONS, read_table
from doorlog.door.features import FEATURE_VALUES, FEATURES, Thresholds, feature_codes
from doorlog.door.model import DoorModel
from doorlog.door.noise import (
    COMBINATIONS,
    SAMPLES,
    BadSigma,
    BoxSigma,
    NoiseModel,
    combination_index,
    door_sigmas,
    feature_distribution,
    feature_marginals,
    marginals_of,
    perturb,
)
from doorlog.door.soft import hard_answers, soft_answers, virtual_evidence_program
from doorlog.door.supports import ACTION_ATOMS, FEATURE_ATOMS, POINT_ATOMS
from doorlog.program import Program

ROOT = pathlib.Path(__file__).resolve().parents[1]
TABLE = read_table(ROOT / "data" / "doors.csv")


@pytest.fixture(scope="module")
def learnt_door() -> DoorModel:
    return DoorModel("door").fit(TABLE)


# --- the noise model ----------------------------------------------------------

def test_sigma_is_a_fraction_of_the_box_or_pixels_per_coordinate():
    boxes = np.array([[0, 0, 100, 200, 10, 20, 30, 60]], dtype=float)
    assert NoiseModel.parse(0.1).in_pixels(boxes).tolist() == [
        [10, 20, 10, 20, 2, 4, 2, 4]]
    noise = NoiseModel.parse({"door": "3px", "handle": "1,2,3,4px"})
    assert noise.in_pixels(boxes).tolist() == [[3, 3, 3, 3, 1, 2, 3, 4]]
    assert NoiseModel.parse(0).exact and NoiseModel.parse(None).exact
    assert BoxSigma.parse("0.5,0,0,0").values == (0.5, 0, 0, 0)


@pytest.mark.parametrize("bad", [-0.1, "abc", "1,2px,3", True, float("nan"), "1,2"])
def test_a_bad_sigma_is_named(bad):
    with pytest.raises(BadSigma, match="where"):
        BoxSigma.parse(bad, "where")


def test_a_doors_own_sigma_column_overrides_the_model():
    table = read_table(ROOT / "data" / "doors.csv")
    table = type(table)(table.ids[:2], table.boxes[:2], table.actions[:2], table.points[:2],
                        table.names, {"handle_sigma": ["2px", ""]})
    sigmas = door_sigmas(table, NoiseModel.parse(0.0))
    assert sigmas[0].tolist() == [0, 0, 0, 0, 2, 2, 2, 2] and not sigmas[1].any()


def test_no_noise_gives_the_detected_combination_exactly():
    distribution = feature_distribution(TABLE.boxes, np.zeros((len(TABLE), 8)), Thresholds())
    codes = feature_codes(TABLE.boxes)
    assert (distribution.argmax(axis=1) == combination_index(codes)).all()
    assert (distribution.max(axis=1) == 1.0).all()
    assert (COMBINATIONS[combination_index(codes)] == codes).all()


def test_monte_carlo_joint_agrees_with_the_exact_marginals_within_five_standard_errors():
    sigmas = NoiseModel.parse(0.1).in_pixels(TABLE.boxes)
    joint = feature_distribution(TABLE.boxes, sigmas, Thresholds())
    assert np.allclose(joint.sum(axis=1), 1.0)
    estimated, exact = marginals_of(joint), feature_marginals(TABLE.boxes, sigmas, Thresholds())
    for feature in FEATURES:
        error = np.abs(estimated[feature] - exact[feature])
        bound = 5 * np.sqrt(exact[feature] * (1 - exact[feature]) / SAMPLES) + 1 / SAMPLES
        assert (error <= bound).all(), feature
        assert np.allclose(exact[feature].sum(axis=1), 1.0)


def test_the_features_are_not_independent_under_noise():
    # A handle whose width sits on both the aspect-ratio cut (12 / 9.6 = 1.25)
    # and the rel-width cut (12 / 100): both flip together with its width, so
    # the pairs are (square, small) and (small_width, medium), half each.
    boxes = np.array([[0, 0, 100, 200, 10, 100, 22, 109.6]], dtype=float)
    sigmas = np.array([[0, 0, 0, 0, 1, 0, 1, 0]], dtype=float)
    joint = feature_distribution(boxes, sigmas, Thresholds())
    marginals = marginals_of(joint)
    product = np.einsum("a,w->aw", marginals["aspect_ratio"][0], marginals["rel_width"][0])
    pairs = joint[0].reshape(5, 3, -1).sum(axis=2)
    assert np.abs(pairs - product).max() > 0.2
    assert pairs[2, 0] + pairs[3, 1] == pytest.approx(1.0, abs=0.01)


def test_perturbation_is_seeded_and_keeps_boxes_the_right_way_round():
    first, again = perturb(TABLE.boxes, 0.2, seed=4), perturb(TABLE.boxes, 0.2, seed=4)
    assert np.array_equal(first, again) and not np.array_equal(first, TABLE.boxes)
    assert (first[:, 2] > first[:, 0]).all() and (first[:, 7] > first[:, 5]).all()


# --- virtual evidence ---------------------------------------------------------

SMALL = """
0.4::lever.
action(down) :- lever.
action(in) :- \\+ lever.
0.7::aspect_ratio(square); 0.3::aspect_ratio(big_width) :- lever.
0.2::aspect_ratio(square); 0.8::aspect_ratio(big_width) :- \\+ lever.
0.5::y_pos(up_pos); 0.5::y_pos(down_pos) :- lever.
0.1::y_pos(up_pos); 0.9::y_pos(down_pos) :- \\+ lever.
rel_width(small). rel_height(small). x_pos(left_pos).
action_point(center) :- \\+ lever.
0.6::action_point(left); 0.4::action_point(right) :- lever.
"""


def small_likelihood() -> np.ndarray:
    likelihood = np.zeros(len(COMBINATIONS))
    for (ar, y), weight in {("square", "up_pos"): 0.5, ("big_width", "up_pos"): 0.2,
                            ("square", "down_pos"): 0.25, ("small_width", "up_pos"): 0.05}.items():
        codes = [FEATURE_VALUES["aspect_ratio"].index(ar), 0, 0, 0,
                 FEATURE_VALUES["y_pos"].index(y)]
        likelihood[combination_index(np.array(codes))[0]] = weight
    return likelihood


def brute_force_actions(likelihood: np.ndarray) -> dict[str, float]:
    """P(action | detection) by enumerating SMALL's worlds (lever, aspect, y)."""
    ar_given = {True: {"square": 0.7, "big_width": 0.3}, False: {"square": 0.2, "big_width": 0.8}}
    y_given = {True: {"up_pos": 0.5, "down_pos": 0.5}, False: {"up_pos": 0.1, "down_pos": 0.9}}
    joint = dict.fromkeys(("down", "in"), 0.0)
    for lever, ar, y in itertools.product((True, False), ("square", "big_width"),
                                          ("up_pos", "down_pos")):
        codes = [FEATURE_VALUES["aspect_ratio"].index(ar), 0, 0, 0,
                 FEATURE_VALUES["y_pos"].index(y)]
        weight = ((0.4 if lever else 0.6) * ar_given[lever][ar] * y_given[lever][y]
                  * likelihood[combination_index(np.array(codes))[0]])
        joint["down" if lever else "in"] += weight
    total = sum(joint.values())
    return {a: v / total for a, v in joint.items()}


def test_virtual_evidence_matches_brute_force_marginalisation_on_a_small_theory():
    likelihood = small_likelihood()
    expected = brute_force_actions(likelihood)
    batch = BatchQuery(Program.from_string(SMALL), ACTION_ATOMS + POINT_ATOMS,
                       FEATURE_ATOMS + ACTION_ATOMS, "ddnnf")
    answers = soft_answers(batch, likelihood[None], hard=None)
    got = dict(zip(ACTIONS, answers.action_proba[0], strict=True))
    assert got["down"] == pytest.approx(expected["down"], abs=1e-12)
    assert got["in"] == pytest.approx(expected["in"], abs=1e-12)
    engine = Program.from_string(virtual_evidence_program(SMALL, likelihood)).query()
    assert engine["action(down)"] == pytest.approx(expected["down"], abs=1e-12)
    # The lever's point given the MAP action (down) is its own CPT: 0.6 left.
    assert ACTIONS[answers.action[0]] == "down"
    assert answers.point_given_action[0][2] == pytest.approx(0.6, abs=1e-12)


def test_the_answers_follow_the_batchs_queries_whatever_their_order():
    """soft_answers and hard_answers find the action and point columns among the
    batch's queries (a batch asking for the points first answers the same)."""
    likelihood = small_likelihood()[None]
    program = Program.from_string(SMALL)
    usual, reordered = (BatchQuery(program, queries, FEATURE_ATOMS + ACTION_ATOMS, "ddnnf")
                        for queries in (ACTION_ATOMS + POINT_ATOMS, POINT_ATOMS + ACTION_ATOMS))
    codes = COMBINATIONS[[int(likelihood[0].argmax())]]
    for answer in (lambda b: soft_answers(b, likelihood, hard=None),
                   lambda b: hard_answers(b, codes, str)):
        first, second = answer(usual), answer(reordered)
        for name in ("action", "action_proba", "point", "point_given_action",
                     "point_marginal"):
            assert np.allclose(getattr(first, name), getattr(second, name), atol=1e-12), name
    empty = soft_answers(usual, np.zeros((0, len(COMBINATIONS))), hard=None)
    assert empty.action_proba.shape == (0, len(ACTIONS))
    assert empty.point_given_action.shape == (0, len(POINT_ATOMS))


def test_no_noise_gives_exactly_todays_answers(learnt_door):
    today = learnt_door.predict_proba(TABLE)
    for zero in (0, 0.0, {"door": 0, "handle": "0px"}):
        again = learnt_door.predict_proba(TABLE, box_sigma=zero)
        assert all(np.array_equal(a, b) for a, b in zip(today, again, strict=True))


def off_the_cuts(table):
    """The doors whose features a nanopixel of noise leaves alone (a few doors
    have a measurement exactly on a cut point, where any noise splits them)."""
    tiny = feature_distribution(table.boxes, np.full((len(table), 8), 1e-9), Thresholds())
    return table.take(np.flatnonzero(tiny.max(axis=1) == 1.0).tolist())


def test_the_soft_path_with_certain_features_agrees_with_hard_evidence(learnt_door):
    doors = off_the_cuts(TABLE)
    assert len(doors) >= 55
    hard = learnt_door.answer(doors)
    soft = learnt_door.answer(doors, box_sigma="1e-9px")
    assert np.allclose(hard.action_proba, soft.action_proba, atol=1e-12)
    assert np.allclose(hard.point_given_action, soft.point_given_action, atol=1e-12)
    assert np.allclose(hard.point_marginal, soft.point_marginal, atol=1e-12)


def test_noisy_prediction_is_the_engines_exact_query_on_the_written_program(learnt_door):
    door = TABLE.take([3])
    sigmas = door_sigmas(door, NoiseModel.parse(0.1))
    likelihood = learnt_door.feature_distribution(door, sigmas)[0]
    assert (likelihood > 0).sum() >= 3
    program = virtual_evidence_program(learnt_door.program_text_, likelihood)
    engine = Program.from_string(program).query(knowledge="ddnnf")
    got = learnt_door.answer(door, box_sigma=0.1).action_proba[0]
    for a, p in zip(ACTIONS, got, strict=True):
        assert p == pytest.approx(engine[f"action({a})"], abs=1e-9)


# --- learning from uncertain detections -----------------------------------------

def test_vanishing_noise_in_training_recovers_the_closed_form_weights():
    doors = off_the_cuts(TABLE)
    exact = DoorModel("door").fit(doors)
    noisy = DoorModel("door", box_sigma="1e-9px").fit(doors)
    assert noisy.weights_.keys() == exact.weights_.keys()
    for name, value in exact.weights_.items():
        assert noisy.weights_[name] == pytest.approx(value, abs=1e-9), name


def test_noisy_training_is_em_over_the_virtual_evidence(learnt_door):
    noisy = DoorModel("door", box_sigma=0.1).fit(TABLE)
    # Labels are certain, so the kind prior is what it was ...
    assert noisy.weights_["kind(lever)"] == pytest.approx(learnt_door.weights_["kind(lever)"])
    # ... and the learnt P(aspect | knob) is EM's fixpoint: the knobs' expected
    # counts, each door's combinations c weighted by L(c) P(c, labels) under
    # the learnt model itself, smoothed by Laplace's one per value and the soft
    # rule's one for square.
    likelihood = noisy.feature_distribution(TABLE, door_sigmas(TABLE, NoiseModel.parse(0.1)))
    batch = BatchQuery(Program.from_string(noisy.program_text_), ["action(in)"],
                       FEATURE_ATOMS + ACTION_ATOMS + POINT_ATOMS, "ddnnf")
    counts = np.ones(5) + np.array([0, 0, 1, 0, 0])
    for i, action in enumerate(TABLE.actions):
        if action not in ("turnc", "turncc"):
            continue
        support = np.flatnonzero(likelihood[i])
        labels = {f"action({a})": a == action for a in ACTIONS} | {
            f"action_point({p})": p == TABLE.points[i] for p in
            ("up", "down", "left", "right", "center")}
        rows = [{f"{f}({v})": k == code for f, code in zip(FEATURES, COMBINATIONS[c],
                                                          strict=True)
                 for k, v in enumerate(FEATURE_VALUES[f])} | labels for c in support]
        posterior = batch.joint_probabilities(rows)[:, 0] * likelihood[i, support]
        np.add.at(counts, COMBINATIONS[support, 0], posterior / posterior.sum())
    for value, count in zip(FEATURE_VALUES["aspect_ratio"], counts, strict=True):
        name = f"aspect_ratio({value}) :- kind(knob)"
        assert noisy.weights_[name] == pytest.approx(count / counts.sum(), abs=1e-3)
    # and EM moved away from the detector's distribution alone
    detector = np.ones(5) + np.array([0, 0, 1, 0, 0]) + marginals_of(likelihood)[
        "aspect_ratio"][[a in ("turnc", "turncc") for a in TABLE.actions]].sum(axis=0)
    assert not np.allclose(detector / detector.sum(), counts / counts.sum(), atol=1e-3)
