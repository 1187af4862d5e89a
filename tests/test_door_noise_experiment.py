"""``doorlog experiment --noise``: the same perturbed test boxes for every method."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from doorlog.door.data import load_doors
from doorlog.door.experiment import run_experiment
from doorlog.door.noise_experiment import NOISE_METHODS, format_noise_report, run_noise_experiment
from doorlog.door.splits import random_splits

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOORS = load_doors(ROOT / "data" / "doors.csv")


@pytest.fixture(scope="module")
def result():
    return run_noise_experiment(DOORS, random_splits(DOORS, 2, seed=0), [0, 0.1], seed=0)


def test_without_noise_the_relational_rows_are_the_experiments(result):
    splits = random_splits(DOORS, 2, seed=0)
    plain = run_experiment(DOORS, splits, methods=("door", "j48")).method("door")
    hard, soft = result.cells[(0, "hard")], result.cells[(0, "soft")]
    for task in ("action", "action_point"):
        expected = [run.correct for run in plain.task(task).runs]
        assert all(np.array_equal(a, b) for a, b in zip(hard.correct[task], expected,
                                                         strict=True))
        assert all(np.array_equal(a, b) for a, b in zip(soft.correct[task], hard.correct[task],
                                                         strict=True))


def test_noise_changes_answers_and_scores_are_proper(result):
    rows = {(r["sigma"], r["method"]): r for r in result.rows()}
    assert rows[(0.1, "hard")]["action_brier"] != rows[(0, "hard")]["action_brier"]
    for row in rows.values():
        assert 0 <= row["action_brier"] <= 2 and row["action_log_loss"] >= 0
    # Brier and log-loss by hand for one cell: the probabilities of the true classes.
    cell = result.cells[(0.1, "soft")]
    p = np.concatenate(cell.probabilities["action"])
    truth = np.concatenate(cell.truth["action"])
    assert cell.log_loss("action") == pytest.approx(-np.log(p[np.arange(len(p)), truth]).mean())
    report = format_noise_report(result)
    assert all(label in report for label in NOISE_METHODS.values())
    assert json.loads(json.dumps(result.to_dict()))["sigmas"] == [0, 0.1]


@pytest.mark.parametrize("text,expected", [("0,0.1", [0.0, 0.1]), (" 0.05 , 12", [0.05, 12.0])])
def test_noise_sigmas_follow_the_rule_every_sigma_follows(text, expected):
    """``--noise`` takes what BoxSigma.parse takes (any finite fraction >= 0)."""
    from doorlog.door.experiment_command import _sigmas

    assert _sigmas(text) == expected


@pytest.mark.parametrize("text,message", [
    ("0,-0.1", "must be a number >= 0, got -0.1"), ("nan", "must be a number >= 0, got nan"),
    ("inf", "must be a number >= 0"), ("0,,0.1", "expected a number"),
    ("3px", "a fraction of the box size, not pixels")])
def test_a_bad_noise_sigma_is_a_usage_error_naming_it(text, message):
    import argparse

    from doorlog.door.experiment_command import _sigmas

    with pytest.raises(argparse.ArgumentTypeError, match=message) as caught:
        _sigmas(text)
    assert str(caught.value).startswith("sigma: ")
