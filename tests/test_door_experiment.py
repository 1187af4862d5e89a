"""The paper's experiment on data/doors.csv: Tables 2 and 3 are reproduced.

One full run (five 30/30 splits, every method, EM to convergence) is shared
by the tests; its tables are printed in the test output.
"""

from __future__ import annotations

import pathlib
from collections import Counter

import pytest

from doorlog.door.data import ACTION_POINTS, ACTIONS, load_doors
from doorlog.door.experiment import (
    METHODS,
    PLAIN_NAIVE_BAYES,
    PLAIN_NETWORK,
    free_parameters,
    run_experiment,
)
from doorlog.door.report import format_report
from doorlog.door.splits import ExperimentError, random_splits

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOORS = load_doors(ROOT / "data" / "doors.csv")
BY_ID = {door.id: door for door in DOORS}
SEED = 0


@pytest.fixture(scope="module")
def result():
    return run_experiment(DOORS, seed=SEED)


def test_print_tables(result, capsys):
    with capsys.disabled():
        print("\n" + format_report(result))


def test_protocol_five_disjoint_30_30_splits(result):
    assert len(result.splits) == 5
    for split in result.splits:
        assert len(split.train) == len(split.test) == 30
        assert not set(split.train) & set(split.test)
        assert set(split.train) | set(split.test) <= set(BY_ID)
    assert len({split.test for split in result.splits}) == 5
    assert result.splits == random_splits(DOORS, seed=SEED)


def test_every_method_is_tested_on_the_same_doors(result):
    truth = Counter(BY_ID[i].action for split in result.splits for i in split.test)
    points = Counter(BY_ID[i].action_point for split in result.splits for i in split.test)
    assert [m.name for m in result.methods] == list(METHODS)
    for method in result.methods:
        assert method.action.tested == method.point.tested == 150
        rows = dict(zip(ACTIONS, method.action.confusion.sum(axis=1), strict=True))
        assert rows == pytest.approx({a: truth[a] for a in ACTIONS})
        rows = dict(zip(ACTION_POINTS, method.point.confusion.sum(axis=1), strict=True))
        assert rows == pytest.approx({p: points[p] for p in ACTION_POINTS})


def test_same_seed_same_tables(result):
    again = run_experiment(DOORS, seed=SEED, methods=("random", "majority", "j48", "door"))
    assert again.splits == result.splits
    for method in again.methods:
        first = result.method(method.name)
        for task in ("action", "point"):
            assert getattr(method, task).correct == getattr(first, task).correct
            assert (getattr(method, task).confusion == getattr(first, task).confusion).all()
    assert random_splits(DOORS, seed=SEED + 1) != result.splits


def _labels(ids, label):
    return [getattr(BY_ID[i], label) for i in ids]


@pytest.mark.parametrize("label, task", [("action", "action"),
                                         ("action_point", "point")])
def test_random_row_is_its_closed_form(result, label, task):
    scores = getattr(result.method("random"), task)
    for split, correct in zip(result.splits, scores.correct, strict=True):
        train, test = Counter(_labels(split.train, label)), Counter(_labels(split.test, label))
        expected = sum(train[c] / 30 * n for c, n in test.items())
        assert correct == pytest.approx(expected)


@pytest.mark.parametrize("label, task, classes", [("action", "action", ACTIONS),
                                                  ("action_point", "point", ACTION_POINTS)])
def test_majority_row_is_its_closed_form(result, label, task, classes):
    scores = getattr(result.method("majority"), task)
    for split, correct in zip(result.splits, scores.correct, strict=True):
        train = Counter(_labels(split.train, label))
        majority = max(classes, key=lambda c: (train[c], -classes.index(c)))
        assert correct == Counter(_labels(split.test, label))[majority]


@pytest.mark.parametrize("baseline", ["random", "majority"])
def test_relational_door_model_beats_the_baselines(result, baseline):
    ours, theirs = result.method("door"), result.method(baseline)
    assert ours.action.percentage > theirs.action.percentage
    assert ours.point.percentage > theirs.point.percentage


def test_remedies_are_counted(result):
    paper, door = result.method("door_paper").remedies, result.method("door").remedies
    assert paper.training_repaired > 0          # a third of the doors break a hard rule
    assert door.training_repaired == door.test_unobserved == 0
    assert all(n == 2 for n in door.em_iterations)   # fully observed: closed form


def test_background_rules_remove_parameters():
    assert PLAIN_NAIVE_BAYES.action == 7 + 8 * (4 + 2 + 2 + 2 + 2)
    assert PLAIN_NETWORK.point == 8 * 3 * 3 * 4
    paper, door = free_parameters("door_paper"), free_parameters("door")
    assert paper.action == PLAIN_NAIVE_BAYES.action - 6 - 6 - 6
    assert paper.point == 16 * 4
    assert door.total < paper.total < PLAIN_NETWORK.total


@pytest.mark.parametrize("repeats, train_size", [(0, None), (5, 0), (5, 60), (5, 61)])
def test_splits_that_leave_nothing_to_train_or_test_are_errors(repeats, train_size):
    with pytest.raises(ExperimentError):
        random_splits(DOORS, repeats, train_size)
