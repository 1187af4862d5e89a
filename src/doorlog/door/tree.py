"""A C4.5 decision tree on nominal features, computed as Weka's J48 computes it.

The paper compares its probabilistic model with J48, so this follows J48's code
(Weka 3.6: ``C45ModelSelection``, ``C45Split``, ``C45PruneableClassifierTree``,
``Stats.addErrs``) rather than the C4.5 book, down to its tolerances:

- Split selection: only splits that put at least ``min_leaf`` instances in at
  least two branches count; of those, only attributes whose information gain is
  at least the average (minus 1e-3) are candidates, and the best gain ratio
  wins.  Ties go to the attribute declared first.  No split if the best gain
  ratio is 0, if fewer than ``2 * min_leaf`` instances reach the node, or if
  they are all of one class.  Multi-way splits, one branch per declared value.
- After growing, a subtree that does not reduce training errors is collapsed;
  then error-based pruning bottom-up: a subtree becomes a leaf when the leaf's
  pessimistic error (C4.5's upper confidence bound) is at most the subtree's
  plus 0.1.  Subtree raising (J48's default, ``-S`` turns it off) is optional.
- A leaf predicts its majority class, an empty leaf (no training instance took
  that branch) its parent's.  Ties go to the class declared first (``classes``,
  as the order of an ARFF class attribute decides in Weka).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from statistics import NormalDist

from doorlog.door.estimator import InvalidInput, InvalidParameter

SMALL = 1e-6
"""Weka's ``Utils.SMALL``: the tolerance of its ``eq``, ``gr`` and ``smOrEq``."""


@dataclass
class _Node:
    """A node and the training instances (indices) that reach it."""

    rows: list[int]
    counts: list[float]
    attribute: str | None = None
    children: list[_Node] = field(default_factory=list)

    @property
    def is_leaf(self) -> bool:
        return self.attribute is None

    @property
    def total(self) -> float:
        return sum(self.counts)

    def majority(self) -> int:
        """Index of the most frequent class; the first declared one on a tie."""
        best = 0
        for index, count in enumerate(self.counts):
            if count - self.counts[best] > SMALL:
                best = index
        return best

    def errors(self) -> float:
        return self.total - self.counts[self.majority()]

    def make_leaf(self) -> None:
        self.attribute, self.children = None, []


def _walk(node: _Node) -> Iterator[_Node]:
    """The node and all nodes below it."""
    stack = [node]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(node.children)


def added_errors(n: float, e: float, confidence: float) -> float:
    """C4.5's pessimistic extra errors for ``e`` errors in ``n`` (Weka's Stats.addErrs)."""
    if e < 1:
        base = n * (1 - confidence ** (1 / n))
        return base if e == 0 else base + e * (added_errors(n, 1, confidence) - base)
    if e + 0.5 >= n:
        return max(n - e, 0.0)
    z = NormalDist().inv_cdf(1 - confidence)
    f = (e + 0.5) / n
    r = (f + z * z / (2 * n) + z * math.sqrt(f / n - f * f / n + z * z / (4 * n * n))) \
        / (1 + z * z / n)
    return r * n - e


def _n_log_n(x: float) -> float:
    return 0.0 if x < SMALL else x * math.log2(x)


def _gains(bags: list[list[float]]) -> tuple[float, float]:
    """(information gain, gain ratio) of a split given its bag x class counts."""
    per_bag = [sum(bag) for bag in bags]
    per_class = [sum(column) for column in zip(*bags, strict=True)]
    total = sum(per_bag)
    old = _n_log_n(total) - sum(map(_n_log_n, per_class))
    new = sum(_n_log_n(sum(bag)) - sum(map(_n_log_n, bag)) for bag in bags)
    gain = old - new
    if abs(gain) < SMALL:
        return 0.0, 0.0
    gain /= total
    split_info = _n_log_n(total) - sum(map(_n_log_n, per_bag))
    if abs(split_info) < SMALL:
        return gain, 0.0
    return gain, gain / (split_info / total)


class DecisionTree:
    """J48 on nominal features: ``DecisionTree().fit(rows, labels).predict(rows)``."""

    def __init__(self, confidence: float = 0.25, min_leaf: int = 2,
                 subtree_raising: bool = False, prune: bool = True):
        if not 0 < confidence <= 0.5:
            raise InvalidParameter(f"confidence must be in (0, 0.5], got {confidence}")
        if min_leaf < 1:
            raise InvalidParameter(f"min_leaf must be at least 1, got {min_leaf}")
        self.confidence = confidence
        self.min_leaf = min_leaf
        self.subtree_raising = subtree_raising
        self.prune = prune

    def fit(self, rows: Sequence[Mapping[str, str]], labels: Sequence[str],
            values: Mapping[str, Sequence[str]] | None = None,
            classes: Sequence[str] | None = None) -> DecisionTree:
        """Learn from feature dicts and their classes.

        ``values`` declares each attribute's values in order (branch order, and
        attribute order for ties); by default the attributes of the first row,
        each with its observed values sorted.  ``classes`` declares the class
        order for ties; by default the sorted observed labels.
        """
        if not rows or len(rows) != len(labels):
            raise InvalidInput(f"need as many labels as rows (>0), got {len(rows)} rows "
                             f"and {len(labels)} labels")
        if values is None:
            values = {name: sorted({row[name] for row in rows}) for name in rows[0]}
        self.values = {name: list(vals) for name, vals in values.items()}
        self.classes = list(classes) if classes is not None else sorted(set(labels))
        self._x = [self._encode(row) for row in rows]
        self._y = [self._class_index(label) for label in labels]
        self._few_values = self._attributes_with_few_values(len(rows))
        self.root = self._grow(list(range(len(rows))))
        self._collapse(self.root)
        if self.prune:
            self._prune(self.root)
        return self

    def predict(self, rows: Sequence[Mapping[str, str]]) -> list[str]:
        """The class of each row (the tree must be fitted)."""
        return [self.classes[self._leaf(self._encode(row)).majority()] for row in rows]

    def predict_proba(self, rows: Sequence[Mapping[str, str]]) -> list[list[float]]:
        """Each row's class frequencies at the leaf it reaches (its parent's for an
        empty leaf), in ``classes`` order: the distribution ``predict`` takes the
        majority of."""
        result = []
        for row in rows:
            node = self._leaf(self._encode(row))
            result.append([count / node.total for count in node.counts])
        return result

    @property
    def num_leaves(self) -> int:
        return sum(1 for node in _walk(self.root) if node.is_leaf)

    @property
    def size(self) -> int:
        return sum(1 for _ in _walk(self.root))

    def to_text(self) -> str:
        """The tree as Weka's J48 prints it: ``attr = value: class (n/errors)``."""
        lines: list[str] = []
        if self.root.is_leaf:
            lines.append(": " + self._label(self.root, self.root))
        else:
            self._dump(self.root, 0, lines)
        return ("\n".join(lines) + f"\n\nNumber of Leaves  : \t{self.num_leaves}\n"
                f"\nSize of the tree : \t{self.size}\n")

    # -- growing -------------------------------------------------------------------

    def _encode(self, row: Mapping[str, str]) -> dict[str, int]:
        encoded = {}
        for name, vals in self.values.items():
            if name not in row:
                raise InvalidInput(f"row {dict(row)} has no attribute {name!r}")
            if row[name] not in vals:
                raise InvalidInput(f"{name} = {row[name]!r} is not one of {vals}")
            encoded[name] = vals.index(row[name])
        return encoded

    def _class_index(self, label: str) -> int:
        if label not in self.classes:
            raise InvalidInput(f"class {label!r} is not one of {self.classes}")
        return self.classes.index(label)

    def _attributes_with_few_values(self, n: int) -> set[str]:
        """J48 averages the gain only over attributes with < 0.3 n values (all of
        them when every attribute has that many)."""
        few = {name for name, vals in self.values.items() if len(vals) < 0.3 * n}
        return few or set(self.values)

    def _node(self, rows: list[int]) -> _Node:
        counts = [0.0] * len(self.classes)
        for index in rows:
            counts[self._y[index]] += 1
        return _Node(rows, counts)

    def _grow(self, rows: list[int]) -> _Node:
        node = self._node(rows)
        attribute = self._best_split(node)
        if attribute is not None:
            node.attribute = attribute
            node.children = [self._grow(part) for part in self._partition(rows, attribute)]
        return node

    def _partition(self, rows: list[int], attribute: str) -> list[list[int]]:
        parts: list[list[int]] = [[] for _ in self.values[attribute]]
        for index in rows:
            parts[self._x[index][attribute]].append(index)
        return parts

    def _best_split(self, node: _Node) -> str | None:
        if node.total < 2 * self.min_leaf or node.errors() < SMALL:
            return None
        gains: dict[str, tuple[float, float]] = {}
        for attribute in self.values:
            bags = [self._node(part).counts for part in self._partition(node.rows, attribute)]
            if sum(sum(bag) >= self.min_leaf for bag in bags) > 1:
                gains[attribute] = _gains(bags)
        counted = [gain for name, (gain, _) in gains.items() if name in self._few_values]
        if not counted:
            return None
        average = sum(counted) / len(counted)
        best, best_ratio = None, 0.0
        for attribute, (gain, ratio) in gains.items():
            if gain >= average - 1e-3 and ratio - best_ratio > SMALL:
                best, best_ratio = attribute, ratio
        return best

    # -- collapsing and pruning ------------------------------------------------------

    def _collapse(self, node: _Node) -> None:
        if node.is_leaf:
            return
        leaves = [n for n in _walk(node) if n.is_leaf]
        if sum(leaf.errors() for leaf in leaves) >= node.errors() - 1e-3:
            node.make_leaf()
        else:
            for child in node.children:
                self._collapse(child)

    def _leaf_estimate(self, counts: list[float], errors: float) -> float:
        total = sum(counts)
        if total < SMALL:
            return 0.0
        return errors + added_errors(total, errors, self.confidence)

    def _estimate(self, node: _Node) -> float:
        return sum(self._leaf_estimate(n.counts, n.errors()) for n in _walk(node) if n.is_leaf)

    def _estimate_for_rows(self, node: _Node, rows: list[int]) -> float:
        """Estimated errors of ``node``'s subtree if ``rows`` went down it."""
        if node.is_leaf:
            other = self._node(rows)
            return self._leaf_estimate(other.counts, other.errors())
        parts = self._partition(rows, node.attribute)
        return sum(self._estimate_for_rows(child, part)
                   for child, part in zip(node.children, parts, strict=True))

    def _prune(self, node: _Node) -> None:
        if node.is_leaf:
            return
        for child in node.children:
            self._prune(child)
        sizes = [child.total for child in node.children]
        # Weka's Distribution.maxBag: the last of the largest branches.
        largest = node.children[max(range(len(sizes)), key=lambda i: (sizes[i], i))]
        as_leaf = self._leaf_estimate(node.counts, node.errors())
        as_tree = self._estimate(node)
        as_raised = (self._estimate_for_rows(largest, node.rows) if self.subtree_raising
                     else math.inf)
        if as_leaf - (as_tree + 0.1) < SMALL and as_leaf - (as_raised + 0.1) < SMALL:
            node.make_leaf()
        elif as_raised - (as_tree + 0.1) < SMALL:
            node.attribute, node.children = largest.attribute, largest.children
            self._redistribute(node, node.rows)
            self._prune(node)

    def _redistribute(self, node: _Node, rows: list[int]) -> None:
        node.rows, node.counts = rows, self._node(rows).counts
        if not node.is_leaf:
            for child, part in zip(node.children, self._partition(rows, node.attribute),
                                   strict=True):
                self._redistribute(child, part)

    # -- using the tree --------------------------------------------------------------

    def _leaf(self, encoded: dict[str, int]) -> _Node:
        """The leaf a row reaches, or the parent of the empty leaf it reaches."""
        node = self.root
        while not node.is_leaf:
            child = node.children[encoded[node.attribute]]
            if child.total < SMALL:
                return node
            node = child
        return node

    def _label(self, node: _Node, parent: _Node) -> str:
        shown = node if node.total > SMALL else parent
        text = f"{self.classes[shown.majority()]} ({round(node.total, 2)}"
        errors = node.total - node.counts[shown.majority()]
        return text + (f"/{round(errors, 2)})" if errors > SMALL else ")")

    def _dump(self, node: _Node, depth: int, lines: list[str]) -> None:
        for value, child in zip(self.values[node.attribute], node.children, strict=True):
            line = "|   " * depth + f"{node.attribute} = {value}"
            if child.is_leaf:
                lines.append(f"{line}: {self._label(child, node)}")
            else:
                lines.append(line)
                self._dump(child, depth + 1, lines)
