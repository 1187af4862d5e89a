"""The paper's evaluation: five random 30/30 splits, every method on the same splits.

For each split the methods learn from the 30 training doors and answer the 30
test doors: the action, then the action point *for the predicted action*.

- ``random``: draws from the training class frequencies (a
  :class:`~doorlog.door.baselines.RandomClassifier`).  Its row and confusion
  matrix are the exact expectation over its draws, from the split's class
  counts (:func:`~doorlog.door.baselines.expected_random_accuracy`), so the
  table does not depend on one lucky draw.
- ``majority``: the most frequent training action, and the most frequent
  training action point.
- ``j48``: the C4.5 tree (:class:`~doorlog.door.tree.DecisionTree`, Weka's
  J48) on the five discretised features; its action-point tree also takes the
  action as an attribute and is given its own predicted action, as the
  relational models are.
- ``door_paper`` / ``door``: :class:`~doorlog.door.model.DoorModel` with that
  theory (EM on the training half, MAP inference on the test half).

Splits are drawn by ``random.Random(seed)``: split ``k`` is the next sample of
60 distinct doors, the first 30 for training and the other 30 for testing, so
a seed fixes every split for every method.
"""

from __future__ import annotations

import random
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from doorlog.door.baselines import MajorityClassifier, expected_random_accuracy
from doorlog.door.data import ACTION_POINTS, ACTIONS, Door
from doorlog.door.features import FEATURE_VALUES, Thresholds, discretise
from doorlog.door.model import DoorModel, TheoryCache, theory_path
from doorlog.door.tree import DecisionTree
from doorlog.errors import DoorlogError
from doorlog.lfi.parameters import find_parameters
from doorlog.program import Program

METHODS: dict[str, str] = {
    "random": "Random classifier",
    "majority": "Majority classifier",
    "j48": "C4.5 tree (J48)",
    "door_paper": "Relational, door_paper.pl",
    "door": "Relational, door.pl",
}
"""Method name -> label in the tables, in the tables' order."""

THEORY_METHODS = ("door_paper", "door")

PAPER_FIGURES: dict[str, dict[str, float | None]] = {
    task: dict.fromkeys(METHODS) for task in ("action", "action_point")}
"""The paper's published percentages (Tables 2 and 3), by task and method.

None is printed as ``n/a``: the paper's text was not available to this
project when the experiment was written, and no figure is entered from
memory.  Fill them in from the paper (per cent) and the tables show them.
"""


class ExperimentError(DoorlogError):
    """An experiment that cannot be run as asked (too few doors, bad sizes)."""


@dataclass(frozen=True)
class Split:
    """One train/test split, as door ids."""

    number: int
    train: tuple[str, ...]
    test: tuple[str, ...]


@dataclass
class TaskResult:
    """One method on one task over all splits."""

    classes: tuple[str, ...]
    correct: list[float] = field(default_factory=list)
    """Correct test doors per split (an expectation for the random classifier)."""
    confusion: np.ndarray | None = None
    """Counts, true class by row, predicted class by column, summed over splits."""
    tested: int = 0

    def add(self, true: Sequence[str], predicted: Sequence[str]) -> None:
        matrix = np.zeros((len(self.classes), len(self.classes)))
        for t, p in zip(true, predicted, strict=True):
            matrix[self.classes.index(t), self.classes.index(p)] += 1
        self.add_expected(matrix)

    def add_expected(self, matrix: np.ndarray) -> None:
        self.correct.append(float(np.trace(matrix)))
        self.tested += int(round(matrix.sum()))
        self.confusion = matrix if self.confusion is None else self.confusion + matrix

    @property
    def average(self) -> float:
        """Mean correct test doors per split (the paper's "Avg. success")."""
        return float(np.mean(self.correct))

    @property
    def percentage(self) -> float:
        return 100.0 * sum(self.correct) / self.tested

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

    def to_dict(self) -> dict[str, object]:
        data = {"label": self.label, "action": self.action.to_dict(),
                "action_point": self.point.to_dict(), "seconds": self.seconds}
        if self.remedies is not None:
            data["remedies"] = self.remedies.to_dict()
        if self.parameters is not None:
            data["free_parameters"] = {"action": self.parameters.action,
                                       "action_point": self.parameters.point}
        return data


@dataclass
class ExperimentResult:
    seed: int
    splits: list[Split]
    methods: list[MethodResult]
    seconds: float = 0.0

    def method(self, name: str) -> MethodResult:
        return next(m for m in self.methods if m.name == name)

    def to_dict(self) -> dict[str, object]:
        return {"seed": self.seed, "seconds": self.seconds,
                "splits": [{"train": list(s.train), "test": list(s.test)} for s in self.splits],
                "plain_naive_bayes_parameters": PLAIN_NAIVE_BAYES.action,
                "plain_network_parameters": {"action": PLAIN_NETWORK.action,
                                             "action_point": PLAIN_NETWORK.point},
                "methods": {m.name: m.to_dict() for m in self.methods},
                "paper": PAPER_FIGURES}


def paper_splits(doors: Sequence[Door], splits: int = 5, train_size: int = 30,
                 test_size: int = 30, seed: int = 0) -> list[Split]:
    """``splits`` random, disjoint train/test samples of the doors (see module doc)."""
    if splits < 1 or train_size < 1 or test_size < 1:
        raise ExperimentError("splits, training and test sizes must be at least 1")
    if len(doors) < train_size + test_size:
        raise ExperimentError(f"{train_size}/{test_size} splits need {train_size + test_size} "
                              f"doors, the data has {len(doors)}")
    rng = random.Random(seed)
    ids = [door.id for door in doors]
    result = []
    for number in range(1, splits + 1):
        sample = rng.sample(ids, train_size + test_size)
        result.append(Split(number, tuple(sample[:train_size]), tuple(sample[train_size:])))
    return result


Progress = Callable[[str, int], None]


def run_experiment(doors: Sequence[Door], *, splits: int = 5, seed: int = 0,
                   thresholds: Thresholds | None = None,
                   methods: Sequence[str] = tuple(METHODS),
                   train_size: int = 30, test_size: int = 30,
                   progress: Progress | None = None) -> ExperimentResult:
    """Every method on the same splits; see the module docstring."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ExperimentError(f"unknown methods {unknown} (known: {', '.join(METHODS)})")
    started = time.perf_counter()
    chosen = paper_splits(doors, splits, train_size, test_size, seed)
    by_id = {door.id: door for door in doors}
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
    true_actions = [d.action for d in test]
    true_points = [d.action_point for d in test]
    if name == "random":
        result.action.add_expected(_expected_confusion(
            [d.action for d in train], true_actions, ACTIONS))
        result.point.add_expected(_expected_confusion(
            [d.action_point for d in train], true_points, ACTION_POINTS))
        return
    if name == "majority":
        actions = _majority(train, test, "action", ACTIONS)
        points = _majority(train, test, "action_point", ACTION_POINTS)
    elif name == "j48":
        actions, points = _tree(train, test, thresholds)
    else:
        actions, points = _relational(name, result.remedies, train, test, thresholds, seed,
                                      theories)
    result.action.add(true_actions, actions)
    result.point.add(true_points, points)


def _expected_confusion(train: Sequence[str], test: Sequence[str],
                        classes: tuple[str, ...]) -> np.ndarray:
    """E[confusion] of drawing predictions from the training frequencies."""
    prior, counts = Counter(train), Counter(test)
    matrix = np.array([[counts[t] * prior[p] / len(train) for p in classes] for t in classes])
    assert abs(np.trace(matrix) - expected_random_accuracy(train, test) * len(test)) < 1e-9
    return matrix


def _majority(train: list[Door], test: list[Door], label: str,
              classes: tuple[str, ...]) -> list[str]:
    model = MajorityClassifier().fit([{}] * len(train), [getattr(d, label) for d in train],
                                     classes=classes)
    return model.predict([{}] * len(test))


def _tree(train: list[Door], test: list[Door], thresholds: Thresholds):
    rows = [discretise(d, thresholds) for d in train]
    test_rows = [discretise(d, thresholds) for d in test]
    action_tree = DecisionTree().fit(rows, [d.action for d in train], FEATURE_VALUES, ACTIONS)
    actions = action_tree.predict(test_rows)
    values = dict(FEATURE_VALUES) | {"action": ACTIONS}
    point_tree = DecisionTree().fit([r | {"action": d.action} for r, d in zip(rows, train,
                                                                                strict=True)],
                                    [d.action_point for d in train], values, ACTION_POINTS)
    points = point_tree.predict([r | {"action": a} for r, a in zip(test_rows, actions,
                                                                     strict=True)])
    return actions, points


def _relational(theory: str, remedies: Remedies, train: list[Door], test: list[Door],
                thresholds: Thresholds, seed: int, theories: TheoryCache):
    model = DoorModel(theory, thresholds=thresholds, seed=seed, theories=theories).fit(train)
    predictions = model.predict_doors(test)
    remedies.training_repaired += len(model.summary.repaired)
    impossible = model.impossible_unsmoothed(test)
    remedies.test_rescued_by_smoothing += sum(
        1 for flag, p in zip(impossible, predictions, strict=True) if flag and not p.unobserved)
    remedies.test_unobserved += sum(1 for p in predictions if p.unobserved)
    remedies.em_iterations.append(model.summary.iterations)
    return [p.action for p in predictions], [p.action_point for p in predictions]
