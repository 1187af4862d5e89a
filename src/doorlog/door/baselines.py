"""The two floors every door model is measured against: guessing and the majority.

Both have the learners' API (``fit(rows, labels, values=None, classes=None)``,
``predict(rows)``) so an experiment can swap them in; they ignore the features.
"""

from __future__ import annotations

import random
from collections import Counter
from collections.abc import Mapping, Sequence

from doorlog.door.estimator import InvalidInput


def _class_order(labels: Sequence[str], classes: Sequence[str] | None) -> list[str]:
    if not labels:
        raise InvalidInput("need at least one training label")
    order = list(classes) if classes is not None else sorted(set(labels))
    unknown = set(labels) - set(order)
    if unknown:
        raise InvalidInput(f"labels {sorted(unknown)} are not among the classes {order}")
    return order


class MajorityClassifier:
    """Predicts the most frequent training class for every row.

    A tie goes to the class declared first in ``classes`` (the sorted labels by
    default), the same rule as the decision tree's leaves.
    """

    def fit(self, rows: Sequence[Mapping[str, str]], labels: Sequence[str],
            values: Mapping[str, Sequence[str]] | None = None,
            classes: Sequence[str] | None = None) -> MajorityClassifier:
        order = _class_order(labels, classes)
        counts = Counter(labels)
        self.prediction = max(order, key=lambda c: (counts[c], -order.index(c)))
        return self

    def predict(self, rows: Sequence[Mapping[str, str]]) -> list[str]:
        return [self.prediction for _ in rows]


class RandomClassifier:
    """Draws each prediction from the training class frequencies.

    ``fit`` reseeds, so the same seed, data and rows give the same predictions;
    its expected accuracy is :func:`expected_random_accuracy`.
    """

    def __init__(self, seed: int = 0):
        self.seed = seed

    def fit(self, rows: Sequence[Mapping[str, str]], labels: Sequence[str],
            values: Mapping[str, Sequence[str]] | None = None,
            classes: Sequence[str] | None = None) -> RandomClassifier:
        order = _class_order(labels, classes)
        counts = Counter(labels)
        self.classes = [c for c in order if counts[c]]
        self.weights = [counts[c] for c in self.classes]
        self._rng = random.Random(self.seed)
        return self

    def predict(self, rows: Sequence[Mapping[str, str]]) -> list[str]:
        return self._rng.choices(self.classes, weights=self.weights, k=len(rows))


def expected_random_accuracy(train_labels: Sequence[str], test_labels: Sequence[str]) -> float:
    """Mean accuracy of RandomClassifier trained on ``train_labels`` over draws:
    the sum over classes c of p_train(c) * n_test(c) / n_test."""
    if not train_labels or not test_labels:
        raise InvalidInput("need at least one training and one test label")
    train, test = Counter(train_labels), Counter(test_labels)
    return sum(train[c] / len(train_labels) * n / len(test_labels) for c, n in test.items())
