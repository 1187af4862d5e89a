"""The paper's evaluation: every method on the same splits, every test door recorded.

For each split (:mod:`doorlog.door.splits`) the methods learn from the
training doors and answer the test doors: the action, then the action point
*for the predicted action*.

- ``random``: draws from the training class frequencies (a
  :class:`~doorlog.door.baselines.RandomClassifier`).  Its row and confusion
  matrix are the exact expectation over its draws, from the split's class
  counts (:func:`~doorlog.door.baselines.expected_random_accuracy`), so the
  table does not depend on one lucky draw; a test door's "correct" is the
  probability that the draw is right.
- ``majority``: the most frequent training action, and the most frequent
  training action point.
- ``j48``: the C4.5 tree (:class:`~doorlog.door.tree.DecisionTree`, Weka's
  J48) on the five discretised features; its action-point tree also takes the
  action as an attribute and is given its own predicted action, as the
  relational models are.
- ``door_paper`` / ``door``: :class:`~doorlog.door.model.DoorModel` with that
  theory (EM on the training half, MAP inference on the test half).

Each method's outcome on each test door of each split is kept (a
:class:`TaskRun` per task and split), so the statistics of
:mod:`doorlog.door.statistics` -- spread across splits, intervals, the paired
tests of each relational model against J48 and the majority class -- and the
per-door JSON come from the same record.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from doorlog.door import paper
from doorlog.door.baselines import MajorityClassifier, expected_random_accuracy
from doorlog.door.data import ACTION_POINTS, ACTIONS, CLASSES, TASKS, Door, DoorTable
from doorlog.door.features import FEATURE_VALUES, Thresholds, discretise
from doorlog.door.model import DoorModel
from doorlog.door.splits import ExperimentError, Split, describe, random_splits
from doorlog.door.statistics import (
    PAIRED_TEST,
    Interval,
    PairedTest,
    paired_test,
    split_interval,
)
from doorlog.door.theories import TheoryCache, theory_path
from doorlog.door.tree import DecisionTree
from doorlog.lfi.parameters import find_parameters
from doorlog.program import Program

METHODS: Mapping[str, str] = MappingProxyType({
    "random": "Random classifier",
    "majority": "Majority classifier",
    "j48": "C4.5 tree (J48)",
    "door_paper": "Relational, door_paper.pl",
    "door": "Relational, door.pl",
})
"""Method name -> label in the tables, in the tables' order."""

THEORY_METHODS = ("door_paper", "door")

BASELINES = ("j48", "majority")
"""What each relational model is compared with, door by door."""


__all__ = ["METHODS", "ExperimentError", "ExperimentResult", "MethodResult", "Split",
           "TaskResult", "TaskRun", "free_parameters", "run_experiment"]


@dataclass(frozen=True, eq=False)
class TaskRun:
    """One method on one task of one split: a row per test door."""

    truth: list[str]
    predicted: list[str] | None
    """None for the random classifier (it draws; its expectation is recorded)."""
    correct: np.ndarray
    """1/0 per door (for the random classifier, the probability of a right draw)."""
    probabilities: np.ndarray
    """(doors, classes): the method's class probabilities, classes in the paper's order."""
    confusion: np.ndarray
    """Counts (expected, for the random classifier): true class by row, predicted by column."""


@dataclass
class TaskResult:
    """One method on one task over all splits."""

    classes: tuple[str, ...]
    runs: list[TaskRun] = field(default_factory=list)

    @property
    def correct(self) -> list[float]:
        """Correct test doors per split (an expectation for the random classifier)."""
        return [float(run.correct.sum()) for run in self.runs]

    @property
    def tested(self) -> int:
        return sum(len(run.truth) for run in self.runs)

    @property
    def confusion(self) -> np.ndarray:
        """Summed over the splits."""
        return np.sum([run.confusion for run in self.runs], axis=0)

    @property
    def average(self) -> float:
        """Mean correct test doors per split (the paper's "Avg. success")."""
        return float(np.mean(self.correct))

    @property
    def percentage(self) -> float:
        return 100.0 * sum(self.correct) / self.tested

    def percentages(self) -> list[float]:
        """Per split, per cent of its test doors."""
        return [100.0 * run.correct.mean() for run in self.runs]

    def to_dict(self) -> dict[str, object]:
        return {"total": self.tested, "average": self.average, "percentage": self.percentage,
                "correct_per_split": self.correct, "classes": list(self.classes),
                "confusion": self.confusion.tolist()}


@dataclass
class Remedies:
    """How often a relational model needed its impossible-door remedies."""

    training_repaired: int = 0
    """Training doors that contradicted the theory: features left unobserved."""
    test_rescued_by_smoothing: int = 0
    """Test doors impossible under the unsmoothed learnt model, possible after smoothing."""
    test_unobserved: int = 0
    """Test doors still impossible after smoothing: features left unobserved."""
    em_iterations: list[int] = field(default_factory=list)

    def to_dict(self) -> dict[str, object]:
        return {"training_repaired": self.training_repaired,
                "test_rescued_by_smoothing": self.test_rescued_by_smoothing,
                "test_unobserved": self.test_unobserved, "em_iterations": self.em_iterations}


@dataclass(frozen=True)
class ParameterCount:
    """Free parameters of a theory's action model and action-point model."""

    action: int
    point: int

    @property
    def total(self) -> int:
        return self.action + self.point


PLAIN_NAIVE_BAYES = ParameterCount(
    len(ACTIONS) - 1 + len(ACTIONS) * sum(len(v) - 1 for v in FEATURE_VALUES.values()), 0)
"""The plain Naive Bayes action model: a prior and a full CPT per feature."""

PLAIN_NETWORK = ParameterCount(
    PLAIN_NAIVE_BAYES.action,
    len(ACTIONS) * len(FEATURE_VALUES["x_pos"]) * len(FEATURE_VALUES["rel_height"])
    * (len(ACTION_POINTS) - 1))
"""The plain Bayesian network: that Naive Bayes and a full CPT
P(point | action, x_pos, rel_height), the paper's action-point parents."""


def free_parameters(theory: str) -> ParameterCount:
    """Free parameters of a theory: 1 per learnable fact or rule, k - 1 per
    annotated disjunction with k learnable heads; counted for the action-point
    model when the head is ``action_point/1``, else for the action model."""
    parameters, _ = find_parameters(Program.from_file(theory_path(theory)).db)
    counts = {"action": 0, "point": 0}
    groups: dict[int, list[str]] = {}
    for p in parameters.values():
        model = "point" if p.clause.head.functor == "action_point" else "action"
        if p.disjunction is None:
            counts[model] += 1
        else:
            groups.setdefault(p.disjunction, []).append(model)
    for models in groups.values():
        counts[models[0]] += len(models) - 1
    return ParameterCount(counts["action"], counts["point"])


@dataclass
class MethodResult:
    name: str
    action: TaskResult
    point: TaskResult
    seconds: float = 0.0
    remedies: Remedies | None = None
    parameters: ParameterCount | None = None

    @property
    def label(self) -> str:
        return METHODS.get(self.name, self.name)

    def task(self, task: str) -> TaskResult:
        return self.action if task == "action" else self.point


@dataclass(frozen=True)
class Comparison:
    """A relational model against a baseline on one task, over the same test doors."""

    method: str
    baseline: str
    task: str
    test: PairedTest


@dataclass
class ExperimentResult:
    seed: int
    splits: list[Split]
    methods: list[MethodResult]
    seconds: float = 0.0

    def method(self, name: str) -> MethodResult:
        return next(m for m in self.methods if m.name == name)

    @property
    def design(self) -> str:
        return describe(self.splits)

    def interval(self, method: MethodResult, task: str) -> Interval:
        """Mean, spread and 95 % interval of the per-split percentages."""
        test = float(np.mean([len(s.test) for s in self.splits]))
        train = float(np.mean([len(s.train) for s in self.splits]))
        return split_interval(method.task(task).percentages(), test, train)

    def comparisons(self) -> list[Comparison]:
        """Each relational model against each baseline, per task (those that ran)."""
        names = {m.name for m in self.methods}
        return [Comparison(theory, baseline, task, self._paired(theory, baseline, task))
                for theory in THEORY_METHODS if theory in names
                for baseline in BASELINES if baseline in names for task in TASKS]

    def comparison(self, method: str, baseline: str, task: str) -> PairedTest | None:
        return next((c.test for c in self.comparisons() if (c.method, c.baseline, c.task)
                     == (method, baseline, task)), None)

    def _paired(self, method: str, baseline: str, task: str) -> PairedTest:
        ours, theirs = self.method(method).task(task), self.method(baseline).task(task)
        scores: Counter[str] = Counter()
        for split, a, b in zip(self.splits, ours.runs, theirs.runs, strict=True):
            for door, x, y in zip(split.test, a.correct, b.correct, strict=True):
                scores[door] += int(round(x - y))
        difference = float(np.mean(np.subtract(ours.percentages(), theirs.percentages())))
        return paired_test(dict(scores), difference, self.seed)

    def to_dict(self) -> dict[str, object]:
        methods = {}
        for m in self.methods:
            data: dict[str, object] = {"label": m.label, "seconds": m.seconds}
            for task in TASKS:
                figure = paper.paper_figure(task, m.name)
                data[task] = m.task(task).to_dict() | self.interval(m, task).to_dict() | {
                    "paper": None if figure is None else {"avg_success": figure.avg_success,
                                                          "percent": figure.percent}}
            if m.remedies is not None:
                data["remedies"] = m.remedies.to_dict()
            if m.parameters is not None:
                data["free_parameters"] = {"action": m.parameters.action,
                                           "action_point": m.parameters.point}
            data["doors"] = [self._doors(m, number) for number in range(len(self.splits))]
            methods[m.name] = data
        return {"seed": self.seed, "seconds": self.seconds, "design": self.design,
                "splits": [{"train": list(s.train), "test": list(s.test), "kind": s.kind}
                           for s in self.splits],
                "plain_naive_bayes_parameters": PLAIN_NAIVE_BAYES.action,
                "plain_network_parameters": {"action": PLAIN_NETWORK.action,
                                             "action_point": PLAIN_NETWORK.point},
                "methods": methods,
                "comparisons": [{"method": c.method, "baseline": c.baseline, "task": c.task}
                                | c.test.to_dict() for c in self.comparisons()],
                "statistics": {"interval": "corrected resampled t (Nadeau and Bengio), 95 %",
                               "paired_test": PAIRED_TEST},
                "paper": paper.to_dict()}

    def _doors(self, method: MethodResult, number: int) -> list[dict[str, object]]:
        """Split ``number``'s test doors: the truth, prediction and probabilities."""
        rows = []
        for j, door in enumerate(self.splits[number].test):
            row: dict[str, object] = {"id": door}
            for task in TASKS:
                run = method.task(task).runs[number]
                row[task] = {"true": run.truth[j],
                             "predicted": None if run.predicted is None else run.predicted[j],
                             "correct": float(run.correct[j]),
                             "probabilities": dict(zip(CLASSES[task],
                                                       map(float, run.probabilities[j]),
                                                       strict=True))}
            rows.append(row)
        return rows


Progress = Callable[[str, int], None]
"""Called with (method, split number) after each method's split."""


def run_experiment(doors: Sequence[Door], splits: Sequence[Split] | None = None, *,
                   seed: int = 0, thresholds: Thresholds | None = None,
                   methods: Sequence[str] = tuple(METHODS),
                   progress: Progress | None = None) -> ExperimentResult:
    """Every method on the same splits (by default the paper's: five random
    halves drawn with ``seed``); see the module docstring."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ExperimentError(f"unknown methods {unknown} (known: {', '.join(METHODS)})")
    started = time.perf_counter()
    chosen = list(splits) if splits is not None else random_splits(doors, seed=seed)
    by_id = {door.id: door for door in doors}
    missing = [i for split in chosen for i in split.train + split.test if i not in by_id]
    if missing:
        raise ExperimentError(f"the splits name door {missing[0]!r}, which is not in the data")
    thresholds = thresholds or Thresholds()
    theories = TheoryCache()  # every split's model reweights the same compiled theory
    results = []
    for name in methods:
        clock = time.perf_counter()
        result = MethodResult(name, TaskResult(ACTIONS), TaskResult(ACTION_POINTS))
        if name in THEORY_METHODS:
            result.remedies, result.parameters = Remedies(), free_parameters(name)
        for split in chosen:
            train = [by_id[i] for i in split.train]
            test = [by_id[i] for i in split.test]
            _run_split(name, result, train, test, thresholds, seed, theories)
            if progress is not None:
                progress(name, split.number)
        result.seconds = time.perf_counter() - clock
        results.append(result)
    return ExperimentResult(seed, chosen, results, time.perf_counter() - started)


def _run_split(name: str, result: MethodResult, train: list[Door], test: list[Door],
               thresholds: Thresholds, seed: int, theories: TheoryCache) -> None:
    truths = {"action": [d.action for d in test], "action_point": [d.action_point for d in test]}
    if name == "random":
        for task in TASKS:
            result.task(task).runs.append(_random_run(
                [getattr(d, task) for d in train], truths[task], CLASSES[task]))
        return
    if name == "majority":
        answers = {task: _majority(train, test, task) for task in TASKS}
    elif name == "j48":
        answers = tree_answers(train, test, thresholds)
    else:
        answers = _relational(name, result.remedies, train, test, thresholds, seed, theories)
    for task in TASKS:
        predicted, probabilities = answers[task]
        result.task(task).runs.append(_run(truths[task], predicted, probabilities,
                                           CLASSES[task]))


def _run(truth: list[str], predicted: list[str], probabilities, classes) -> TaskRun:
    matrix = np.zeros((len(classes), len(classes)))
    for t, p in zip(truth, predicted, strict=True):
        matrix[classes.index(t), classes.index(p)] += 1
    correct = np.array([t == p for t, p in zip(truth, predicted, strict=True)], dtype=float)
    return TaskRun(truth, list(predicted), correct,
                   np.asarray(probabilities, dtype=float).reshape(len(truth), len(classes)),
                   matrix)


def _random_run(train: Sequence[str], truth: list[str], classes: tuple[str, ...]) -> TaskRun:
    """E[confusion] and each door's chance of a right draw from the training frequencies."""
    prior, counts = Counter(train), Counter(truth)
    matrix = np.array([[counts[t] * prior[p] / len(train) for p in classes] for t in classes])
    assert abs(np.trace(matrix) - expected_random_accuracy(train, truth) * len(truth)) < 1e-9
    priors = np.array([prior[c] / len(train) for c in classes])
    correct = np.array([prior[t] / len(train) for t in truth])
    return TaskRun(truth, None, correct, np.tile(priors, (len(truth), 1)), matrix)


def _majority(train: list[Door], test: list[Door], label: str):
    classes = CLASSES[label]
    model = MajorityClassifier().fit([{}] * len(train), [getattr(d, label) for d in train],
                                     classes=classes)
    predicted = model.predict([{}] * len(test))
    return predicted, [[float(c == p) for c in classes] for p in predicted]


def tree_answers(train: list[Door], test: list[Door], thresholds: Thresholds):
    rows = [discretise(d, thresholds) for d in train]
    test_rows = [discretise(d, thresholds) for d in test]
    action_tree = DecisionTree().fit(rows, [d.action for d in train], FEATURE_VALUES, ACTIONS)
    actions = action_tree.predict(test_rows)
    values = dict(FEATURE_VALUES) | {"action": ACTIONS}
    point_tree = DecisionTree().fit([r | {"action": d.action} for r, d in zip(rows, train,
                                                                                strict=True)],
                                    [d.action_point for d in train], values, ACTION_POINTS)
    given = [r | {"action": a} for r, a in zip(test_rows, actions, strict=True)]
    return {"action": (actions, action_tree.predict_proba(test_rows)),
            "action_point": (point_tree.predict(given), point_tree.predict_proba(given))}


def _relational(theory: str, remedies: Remedies, train: list[Door], test: list[Door],
                thresholds: Thresholds, seed: int, theories: TheoryCache):
    model = DoorModel(theory, thresholds=thresholds, seed=seed, theories=theories).fit(
        DoorTable.from_doors(train))
    answers = model.answer(DoorTable.from_doors(test))
    remedies.training_repaired += len(model.summary_.repaired)
    impossible = model.impossible_unsmoothed(DoorTable.from_doors(test))
    remedies.test_rescued_by_smoothing += sum(
        1 for flag, dropped in zip(impossible, answers.unobserved, strict=True)
        if flag and not dropped)
    remedies.test_unobserved += sum(1 for dropped in answers.unobserved if dropped)
    remedies.em_iterations.append(model.summary_.iterations)
    labels = answers.labels()
    return {"action": (list(labels[:, 0]), answers.action_proba),
            "action_point": (list(labels[:, 1]), answers.point_given_action)}
