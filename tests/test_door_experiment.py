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
from doorlog.door.splits import ExperimentError, fold_splits, random_splits
from doorlog.errors import InvalidFileError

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


# --- the paper's figures --------------------------------------------------------------

def test_the_tables_show_the_papers_figures_beside_ours(result):
    report = format_report(result)
    table2, table3 = report.split("Table 3.")[0], report.split("Table 3.")[1].split("\n\n")[0]
    rows = {line.split("  ")[0]: line for line in table2.splitlines()}
    assert "28.67 % (8.6)" in rows["Random classifier"]
    assert "30.67 % (9.2)" in rows["Majority classifier"]
    assert "71.33 % (21.4)" in rows["C4.5 tree (J48)"]
    assert "78.67 % (23.6)" in rows["Relational, door_paper.pl"]
    assert "78.67 % (23.6)" in rows["Relational, door.pl"]
    assert "76.67 % (23)" in table3 and "53.33 % (16)" in table3


def test_the_papers_figures_are_the_shared_copys():
    import json

    from conftest import shared_dir

    from doorlog.door.paper import PAPER_FIGURES
    tables = json.loads((shared_dir("paper") / "tables.json").read_text())
    for task in ("action", "action_point"):
        for method, figure in PAPER_FIGURES[task].items():
            assert (figure.avg_success, figure.percent) == (
                tables[task][method]["avg_success"], tables[task][method]["percent"])
        assert set(PAPER_FIGURES[task]) == set(tables[task])


# --- statistics in the tables and the JSON ---------------------------------------------

def test_tables_have_spread_intervals_and_paired_p_values(result):
    table = format_report(result).split("\n\n")[0]
    header = table.splitlines()[1]
    assert all(name in header for name in ("Std", "95 % CI", "Paper", "p vs J48",
                                           "p vs majority"))
    door_row = next(line for line in table.splitlines() if line.startswith("Relational, door.pl"))
    test = result.comparison("door", "majority", "action")
    assert f"{test.p_value:.3f}" in door_row or "< 0.001" in door_row


def test_json_records_every_test_door_and_the_statistics(result):
    data = result.to_dict()
    door = data["methods"]["door"]
    assert len(door["doors"]) == 5 and all(len(split) == 30 for split in door["doors"])
    for split, records in zip(result.splits, door["doors"], strict=True):
        assert [r["id"] for r in records] == list(split.test)
        for record in records:
            truth = BY_ID[record["id"]]
            assert record["action"]["true"] == truth.action
            assert record["action_point"]["true"] == truth.action_point
            assert record["action"]["correct"] == (record["action"]["predicted"]
                                                   == truth.action)
            assert sum(record["action"]["probabilities"].values()) == pytest.approx(1)
    per_split = [100 * sum(r["action"]["correct"] for r in split) / 30
                 for split in door["doors"]]
    assert door["action"]["mean"] == pytest.approx(sum(per_split) / 5)
    assert data["methods"]["random"]["doors"][0][0]["action"]["predicted"] is None
    compared = {(c["method"], c["baseline"], c["task"]): c for c in data["comparisons"]}
    assert set(compared) == {(m, b, t) for m in ("door_paper", "door")
                             for b in ("j48", "majority") for t in ("action", "action_point")}
    majority = data["methods"]["majority"]["doors"]
    differences = [sum(r["action"]["correct"] for r in ours) / 0.3
                   - sum(r["action"]["correct"] for r in theirs) / 0.3
                   for ours, theirs in zip(door["doors"], majority, strict=True)]
    assert compared[("door", "majority", "action")]["difference_points"] == pytest.approx(
        sum(differences) / 5)
    assert data["paper"]["figures"]["action"]["relational"]["percent"] == 78.67


# --- other designs and data sets ----------------------------------------------------------

QUICK = ("random", "majority", "j48", "door")


def test_k_fold_tests_every_door_exactly_once():
    splits = fold_splits(DOORS, 7, seed=3)
    tested = [i for s in splits for i in s.test]
    assert sorted(tested) == sorted(BY_ID) and len(tested) == 60
    assert [len(s.test) for s in splits] == [9, 9, 9, 9, 8, 8, 8]
    assert all(set(s.train) == set(BY_ID) - set(s.test) for s in splits)
    result = run_experiment(DOORS, splits, methods=QUICK)
    assert result.design == "7-fold cross-validation, 60 doors"
    assert result.method("door").action.tested == 60


def test_a_data_set_of_forty_doors_is_split_in_halves():
    splits = random_splits(DOORS[:40], repeats=3, seed=1)
    assert all(len(s.train) == len(s.test) == 20 for s in splits)
    result = run_experiment(DOORS[:40], splits, methods=QUICK)
    assert "3 random splits, 20 training / 20 test doors" in format_report(result)
    assert random_splits(DOORS[:40], 2, train_size=25)[0].test.__len__() == 15


def test_the_plot_has_no_empty_panel_and_shows_expected_counts_with_decimals(result, tmp_path):
    pytest.importorskip("matplotlib")
    from doorlog.door.report import write_plot

    write_plot(result, tmp_path / "plot.svg")
    svg = (tmp_path / "plot.svg").read_text()
    # two bar charts and a confusion matrix per method and task: 2 + 2 x 5 panels, each used
    assert svg.count('<g id="axes_') == 2 + 2 * len(result.methods)
    assert svg.count('<g id="patch_') > 2 + 2 * len(result.methods)
    random_center = result.method("random").point.confusion[-1, -1]
    assert random_center != round(random_center) and f"{random_center:.1f}" in svg


def test_a_figure_is_saved_whole_or_not_at_all(tmp_path):
    """plotting.save_figure: the format from the extension, the figure closed, and a
    figure that fails to draw leaves the old file as it was (drawn in memory first)."""
    pytest.importorskip("matplotlib")
    from doorlog.door.plotting import file_pyplot, save_figure

    target = tmp_path / "figure.png"
    pyplot = file_pyplot(target)
    figure = pyplot.figure()
    figure.gca().plot([0, 1], [1, 0])
    save_figure(figure, target)
    assert target.read_bytes().startswith(b"\x89PNG") and not pyplot.get_fignums()
    broken = pyplot.figure()
    broken.gca().text(0, 0, "$\\undefinedmacro$")   # mathtext that cannot be drawn
    with pytest.raises(ValueError):
        save_figure(broken, target)
    assert target.read_bytes().startswith(b"\x89PNG") and not pyplot.get_fignums()
    with pytest.raises(InvalidFileError, match="one of .png, .svg, .pdf"):
        file_pyplot(tmp_path / "figure.jpg")
