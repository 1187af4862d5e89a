"""A door model's answers under uncertain detections (virtual evidence).

``theories/detection.pl`` states the encoding and why it is exact: with a
detection likelihood ``L(c)`` over the 405 feature combinations,
P(query | boxes) = sum_c L(c) P(query, c) / sum_c L(c) P(c).  Here it is
evaluated on the model's compiled circuit: one batched pass gives P(c, a)
and P(point, c, a) for every combination ``c`` some door can have and every
action ``a`` (:meth:`~doorlog.batch.BatchQuery.joint_probabilities`), and the
likelihoods weight them, so doors with any number of plausible combinations
cost one pass together.  :func:`virtual_evidence_program` writes the same
query as a ProbLog program, for the engine's own exact inference (the tests
compare the two) or for anyone who wants to read or rerun it.

A door whose every plausible combination is impossible under the theory (the
hard rules of ``door_paper.pl``) has no answer from its likelihood; it is
answered as a door without noise, from its most probable combination, with
the remedy of :mod:`doorlog.door.remedies` (and its unobserved features
reported), so the remedy is the same with and without noise.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.door.answers import Answers
from doorlog.door.counting import evidence, first_best
from doorlog.door.data import ACTION_POINTS, ACTIONS
from doorlog.door.features import FEATURE_VALUES, FEATURES
from doorlog.door.noise import COMBINATIONS
from doorlog.door.remedies import make_possible
from doorlog.door.supports import ACTION_ATOMS, POINT_ATOMS, one_hot

__all__ = ["SoftJoint", "concatenated", "expected_rows", "hard_answers", "soft_answers",
           "virtual_evidence_program"]


class SoftJoint:
    """P(c, a) and P(point, c, a) from the circuit, for the combinations ``c``
    that some door's likelihood supports and every action ``a``."""

    def __init__(self, batch: BatchQuery, likelihood: np.ndarray):
        self.support = np.flatnonzero(likelihood.any(axis=0))
        rows = [evidence(COMBINATIONS[c]) | one_hot("action", ACTIONS, a)
                for c in self.support for a in ACTIONS]
        width = 1 + len(batch.queries)   # P(evidence), then P(query, evidence) per query
        joint = batch.joint_probabilities(rows) if rows else np.zeros((0, width))
        joint = joint.reshape(len(self.support), len(ACTIONS), width)
        self.action = joint[:, :, 0]
        """(combinations, actions): P(c, a)."""
        self.point = joint[:, :, [1 + i for i in query_columns(batch, POINT_ATOMS)]]
        """(combinations, actions, points): P(point, c, a)."""

    def weigh(self, likelihood: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(doors, actions) sum_c L(c) P(c, a), and (doors, actions, points)
        sum_c L(c) P(point, c, a): the unnormalised answers of each door."""
        weights = likelihood[:, self.support]
        return weights @ self.action, np.einsum("dc,cap->dap", weights, self.point)


def hard_answers(batch: BatchQuery, codes: np.ndarray,
                 describe: Callable[[int], str]) -> Answers:
    """The answers for distinct rows of feature codes, observed as they are (the
    remedy unobserves the features that make a row impossible)."""
    rows, dropped, answers = make_possible(batch, [evidence(row) for row in codes], describe)
    action_columns = query_columns(batch, ACTION_ATOMS)
    point_columns = query_columns(batch, POINT_ATOMS)
    actions = answers[:, action_columns]
    best = first_best(actions)
    given = [row | one_hot("action", ACTIONS, ACTIONS[b])
             for row, b in zip(rows, best, strict=True)]
    points = (batch.probabilities(given)[:, point_columns] if given
              else np.zeros((0, len(ACTION_POINTS))))
    return Answers(best, actions, first_best(points), points, answers[:, point_columns],
                   dropped)


def query_columns(batch: BatchQuery, atoms: tuple[str, ...]) -> list[int]:
    """Where each of ``atoms`` is among the batch's queries (the answers' columns
    follow the batch, whatever order it was built in)."""
    position = {str(query): i for i, query in enumerate(batch.queries)}
    return [position[atom] for atom in atoms]


def soft_answers(batch: BatchQuery, likelihood: np.ndarray,
                 hard: Callable[[np.ndarray], Answers] | None) -> Answers:
    """Answers for doors with ``likelihood`` ``(doors, 405)`` over the feature
    combinations; ``hard(codes)`` answers doors given their feature codes
    ``(k, 5)`` as the model does without noise (the fallback above)."""
    action_joint, point_joint = SoftJoint(batch, likelihood).weigh(likelihood)
    total = action_joint.sum(axis=1)
    possible = total > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        action_proba = action_joint / total[:, None]
        best = first_best(np.where(possible[:, None], action_proba, 0.0))
        chosen = np.arange(len(best))
        given = point_joint[chosen, best] / action_joint[chosen, best][:, None]
        marginal = point_joint.sum(axis=1) / total[:, None]
    answers = Answers(best, action_proba, first_best(np.nan_to_num(given)), given, marginal,
                      [() for _ in best])
    if possible.all():
        return answers
    fallback = hard(COMBINATIONS[likelihood[~possible].argmax(axis=1)])
    return _merged(answers, ~possible, fallback)


ANSWER_ARRAYS = ("action", "action_proba", "point", "point_given_action", "point_marginal")


def _merged(answers: Answers, rows: np.ndarray, other: Answers) -> Answers:
    """``answers`` with its ``rows`` taken from ``other`` (in order)."""
    arrays = {}
    for name in ANSWER_ARRAYS:
        array = getattr(answers, name).copy()
        array[rows] = getattr(other, name)
        arrays[name] = array
    unobserved = list(answers.unobserved)
    for k, i in enumerate(np.flatnonzero(rows)):
        unobserved[i] = other.unobserved[k]
    return Answers(unobserved=unobserved, **arrays)


def concatenated(first: Answers, second: Answers) -> Answers:
    """The rows of ``first``, then those of ``second``."""
    return Answers(unobserved=[*first.unobserved, *second.unobserved], **{
        name: np.concatenate([getattr(first, name), getattr(second, name)])
        for name in ANSWER_ARRAYS})


def detection_rules() -> str:
    """The text of ``theories/detection.pl`` (the encoding and its justification)."""
    return (resources.files("doorlog") / "theories" / "detection.pl").read_text(
        encoding="utf-8")


def virtual_evidence_program(model_text: str, likelihood: np.ndarray,
                             queries: tuple[str, ...] = ("action(_)",)) -> str:
    """A ProbLog program whose answer to ``queries`` is P(query | boxes) for one
    door with ``likelihood`` (405,) over the combinations: the model, the
    detection rule, one ``L(c)::noise(c)`` fact per combination with ``L(c) > 0``,
    and ``evidence(detected)``."""
    facts = []
    for c in np.flatnonzero(likelihood):
        values = [FEATURE_VALUES[f][k] for f, k in zip(FEATURES, COMBINATIONS[c], strict=True)]
        facts.append(f"{float(likelihood[c])!r}::noise({', '.join(values)}).\n")
    return (model_text + "\n" + detection_rules() + "".join(facts) + "evidence(detected).\n"
            + "".join(f"query({q}).\n" for q in queries))


def expected_rows(likelihood: np.ndarray, labels: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Training doors with uncertain features as weighted rows: for each door
    (``likelihood`` ``(n, 405)``, ``labels`` ``(n, 2)`` codes) a row of feature
    and label codes per combination it can have, weighted by its likelihood
    normalised to 1, so that a door counts once in total (EM's start: the
    detector's distribution; :func:`posterior_weights` then reweights).
    Returns (codes, door of each row, weights), doors in order and each door's
    most probable combination first."""
    codes, doors, weights = [], [], []
    for i, row in enumerate(likelihood):
        support = np.flatnonzero(row)
        support = support[np.argsort(-row[support], kind="stable")]
        codes.append(np.column_stack([COMBINATIONS[support],
                                      np.repeat(labels[i:i + 1], len(support), axis=0)]))
        doors.append(np.full(len(support), i))
        weights.append(row[support] / row[support].sum())
    return np.concatenate(codes), np.concatenate(doors), np.concatenate(weights)


def posterior_weights(batch: BatchQuery, examples: list[dict[str, bool]], likelihood: np.ndarray,
                      row_of: np.ndarray, door_of: np.ndarray, previous: np.ndarray
                      ) -> tuple[np.ndarray, float]:
    """EM's E-step over the virtual evidence of the training doors: each
    (door, combination) row's weight becomes P(combination | the door's labels,
    its boxes) = L(c) P(c, labels) / sum over the door's rows, under the
    model of ``batch``; ``examples[row_of[r]]`` is row r's evidence.  Returns
    the weights and the largest change from ``previous``."""
    joint = batch.joint_probabilities(examples)[:, 0][row_of] * likelihood
    total = np.bincount(door_of, joint)[door_of]
    weights = np.where(total > 0, joint / np.where(total > 0, total, 1.0), likelihood)
    return weights, float(np.abs(weights - previous).max())
