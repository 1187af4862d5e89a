"""What a door model answers: per door, as arrays (:class:`DoorAnswers`) or as
one :class:`Prediction` each; and what ``fit`` did (:class:`FitSummary`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from doorlog.door.data import ACTION_POINTS, ACTIONS


@dataclass(frozen=True)
class Prediction:
    """One door's answer: MAP action, then MAP action point for that action."""

    door_id: str
    action: str
    action_probabilities: dict[str, float]
    action_point: str
    point_probabilities: dict[str, float]
    """P(point | features, the MAP action): what chose ``action_point``."""
    point_marginal: dict[str, float] = field(default_factory=dict)
    """P(point | features), the action marginalised out."""
    unobserved: tuple[str, ...] = ()
    """Features the remedy left unobserved (empty for an ordinary door)."""

    def to_dict(self) -> dict[str, object]:
        return {"id": self.door_id, "action": self.action,
                "action_probabilities": self.action_probabilities,
                "action_point": self.action_point,
                "point_probabilities": self.point_probabilities,
                "point_probabilities_marginal": self.point_marginal,
                "unobserved_features": list(self.unobserved)}


@dataclass(frozen=True, eq=False)
class Answers:
    """The answers for some distinct feature combinations (classes in the paper's order)."""

    action: np.ndarray
    """MAP action, as an index into ACTIONS."""
    action_proba: np.ndarray
    """P(action | features), columns in ACTIONS order."""
    point: np.ndarray
    """MAP action point given the MAP action, as an index into ACTION_POINTS."""
    point_given_action: np.ndarray
    """P(point | features, MAP action), columns in ACTION_POINTS order."""
    point_marginal: np.ndarray
    """P(point | features), columns in ACTION_POINTS order."""
    unobserved: list[tuple[str, ...]]
    """Features the remedy left unobserved (empty for an ordinary door)."""


class DoorAnswers:
    """Every door's answers: the attributes of :class:`Answers`, one row per door.

    Doors with the same features have the same answers, so they are held once
    per distinct combination (``distinct``), and ``rows[i]`` is door i's.
    """

    def __init__(self, ids: list[str], rows: np.ndarray, distinct: Answers):
        self.ids, self.rows, self.distinct = ids, rows, distinct

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def action(self) -> np.ndarray:
        return self.distinct.action[self.rows]

    @property
    def action_proba(self) -> np.ndarray:
        return self.distinct.action_proba[self.rows]

    @property
    def point(self) -> np.ndarray:
        return self.distinct.point[self.rows]

    @property
    def point_given_action(self) -> np.ndarray:
        return self.distinct.point_given_action[self.rows]

    @property
    def point_marginal(self) -> np.ndarray:
        return self.distinct.point_marginal[self.rows]

    @property
    def unobserved(self) -> list[tuple[str, ...]]:
        return [self.distinct.unobserved[k] for k in self.rows]

    def labels(self) -> np.ndarray:
        """``(n, 2)``: each door's predicted action and action point, as names."""
        result = np.empty((len(self), 2), dtype=object)
        result[:, 0] = np.array(ACTIONS, dtype=object)[self.action]
        result[:, 1] = np.array(ACTION_POINTS, dtype=object)[self.point]
        return result

    def predictions(self) -> list[Prediction]:
        d = self.distinct
        return [Prediction(door_id, ACTIONS[d.action[k]], _named(ACTIONS, d.action_proba[k]),
                           ACTION_POINTS[d.point[k]],
                           _named(ACTION_POINTS, d.point_given_action[k]),
                           _named(ACTION_POINTS, d.point_marginal[k]), d.unobserved[k])
                for door_id, k in zip(self.ids, self.rows, strict=True)]


@dataclass
class FitSummary:
    """What ``fit`` did, for reports: EM's run and the remedies it needed."""

    doors: int
    iterations: int
    log_likelihood: float
    repaired: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Training door id -> features left unobserved (it contradicted the theory)."""
    unsupported: list[str] = field(default_factory=list)
    """Parameters no training door informed (smoothed to uniform)."""
    distinct: int = 0
    """Distinct (features, labels) combinations among the training doors."""


def _named(names: Sequence[str], values: np.ndarray) -> dict[str, float]:
    return {name: float(value) for name, value in zip(names, values, strict=True)}
