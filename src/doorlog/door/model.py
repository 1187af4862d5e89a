"""The relational door model: a ProbLog theory, learnt from doors, asked about doors.

``DoorModel(theory="door").fit(X, y)`` is a scikit-learn estimator (the
contract in :mod:`doorlog.door.estimator`; the input forms in
:mod:`doorlog.door.inputs`) over the pipeline the paper describes: each
door's two boxes become the five discretised features
(:mod:`doorlog.door.features`), EM learns the theory's ``t(_)`` parameters
from the labelled training doors (:func:`doorlog.lfi.learn`), the remedies of
:mod:`doorlog.door.remedies` smooth them and keep every door answerable, and a
test door's MAP action and then its MAP action point *for that action* come
from exact inference, all doors in one batched pass
(:class:`doorlog.batch.BatchQuery`).

Doors are counted, not looped over: the model sees a door only through its
five discrete features (and, in training, its two labels), so ``fit`` and
``predict`` work on the distinct combinations with their counts
(:mod:`doorlog.door.counting`), and 100,000 doors cost little more than
reading them.
The circuits do not depend on the doors or the learnt values, so a
:class:`TheoryCache` grounds and compiles each theory's once and every fit
only reweights them.

Ties between equally probable classes (within ``TIE_TOLERANCE``) go to the
class listed first in ``ACTIONS`` / ``ACTION_POINTS``, the paper's order.
"""

from __future__ import annotations

import json
import numbers
import pathlib
from collections.abc import Callable, Mapping
from dataclasses import replace

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.door.answers import DoorAnswers, FitSummary, Prediction
from doorlog.door.counting import distinct_rows, evidence
from doorlog.door.data import ACTION_POINTS, ACTIONS
from doorlog.door.estimator import Estimator, InvalidParameter, not_fitted
from doorlog.door.explain import Explanation, explain
from doorlog.door.features import Thresholds, ThresholdsError, feature_codes
from doorlog.door.inputs import as_table
from doorlog.door.noise import NoiseModel, door_sigmas, feature_distribution
from doorlog.door.remedies import (
    PSEUDO_COUNT,
    repair_training,
    smooth,
    soft_rule_counts,
)
from doorlog.door.soft import (
    concatenated,
    hard_answers,
    posterior_weights,
    soft_answers,
)
from doorlog.door.sources import DoorCsvSource
from doorlog.door.supports import parameter_values
from doorlog.door.theories import CompiledTheory, TheoryCache, model_batch, theory_path
from doorlog.door.training import streamed_rows, table_rows, weighted_examples
from doorlog.errors import DoorlogError, InvalidFileError
from doorlog.kc.circuit import compilers
from doorlog.lfi import LearnResult, learn
from doorlog.lfi.parameters import Parameter, find_parameters, learnt_text

THRESHOLDS_TAG = "% doorlog-thresholds: "
"""A learnt model file names the discretiser thresholds it was learnt with."""


KNOWLEDGE = "ddnnf"
"""The door model's compiler.  Both are exact and learn the same model, but the
door theories' circuits are much smaller and shallower as d-DNNF, and an E-step
costs per level (benchmarks/README.md, the door experiment on d-DNNF)."""

NOISE = 1e-12
"""Learnt values below this are EM's rounding residue (a head no training door
reached comes out near 1e-31, not 0) and count as 0 when asking which doors
the unsmoothed model rules out."""

NOISE_EM_ITERATIONS, NOISE_EM_TOLERANCE = 30, 1e-4
"""Training under noise: EM over the virtual evidence stops when no door's
weight on any feature combination changes by more than the tolerance; it
converges linearly, so the iteration cap is a guard, not the usual stop."""

POINT_PROBABILITIES = ("marginal", "given_action")
"""``predict_proba``'s two readings of P(action point): see ``DoorModel.predict_proba``."""


class DoorModelError(DoorlogError):
    """A door model asked for what it cannot give (no training doors, no counts)."""


class DoorModel(Estimator):
    """A door theory with learnable parameters, as a scikit-learn estimator.

    Parameters (stored as given; ``fit`` checks them): ``theory`` a shipped
    theory's name or a file; ``thresholds`` the discretiser's cut points (a
    :class:`Thresholds`, a dict of cut lists, a JSON file, or None for the
    defaults); ``pseudo_count`` Laplace's pseudo-count; ``max_iter`` and
    ``min_improvement`` EM's stopping rule; ``seed`` EM's start values;
    ``knowledge`` the compiler; ``theories`` a :class:`TheoryCache` to share
    compiled theories with other models (None: the model's own, ``theories_``);
    ``box_sigma`` the detector's noise (:class:`~doorlog.door.noise.NoiseModel`:
    ``0.05`` is 5 % of each box's size, ``"3px"`` three pixels, a dict per box;
    None or 0 for exact boxes), used in training (EM over the virtual
    evidence: each door's feature combinations weighted by P(combination |
    its labels, its boxes), from the detector's distribution until the
    weights settle) and as the default of every prediction; a door's own ``door_sigma`` /
    ``handle_sigma`` columns override it for that door.

    After ``fit``: ``classes_`` (the two label sets, each sorted: every class
    the theory can predict, seen in training or not, so that probability
    columns are the same for every fit), ``n_features_in_`` and, for a
    DataFrame, ``feature_names_in_``; ``weights_`` (the learnt, smoothed
    parameters by clause), ``program_text_`` (the learnt program),
    ``thresholds_``, ``n_iter_`` and ``summary_`` (a :class:`FitSummary`).
    """

    def __init__(self, theory: str | pathlib.Path = "door", *,
                 thresholds: Thresholds | Mapping | str | pathlib.Path | None = None,
                 pseudo_count: float = PSEUDO_COUNT, max_iter: int = 1000,
                 min_improvement: float = 1e-10, seed: int | None = 0,
                 knowledge: str = KNOWLEDGE, theories: TheoryCache | None = None,
                 box_sigma: object = None):
        self.theory = theory
        self.thresholds = thresholds
        self.pseudo_count = pseudo_count
        self.max_iter = max_iter
        self.min_improvement = min_improvement
        self.seed = seed
        self.knowledge = knowledge
        self.theories = theories
        self.box_sigma = box_sigma

    # --- learning ----------------------------------------------------------------

    def fit(self, X: object, y: object = None) -> DoorModel:
        """Learn the theory's parameters from labelled doors, then smooth them.

        ``X`` the doors' boxes and ``y`` their labels, or ``X`` alone as rows
        that carry their labels (see :mod:`doorlog.door.inputs`), or a
        :class:`~doorlog.door.sources.DoorCsvSource`, read in chunks (see
        :mod:`doorlog.door.training`).
        """
        path, thresholds = self._checked_parameters()
        noise = NoiseModel.parse(self.box_sigma)
        if isinstance(X, DoorCsvSource):
            training, feature_names = streamed_rows(X, thresholds, noise, self.seed or 0), None
        else:
            table, feature_names = as_table(X, y, require_labels=True)
            training = table_rows(table, thresholds, noise, self.seed or 0)
        if not training.doors:
            raise DoorModelError("No training doors to learn from")
        rows, noisy = training.rows, training.noisy
        counts = np.array(rows.counts)
        source = path.read_text(encoding="utf-8")
        self.theories_ = self.theories or getattr(self, "theories_", None) or TheoryCache()
        theory = self.theories_.theory(path, source, self.seed, self.knowledge)

        def describe(k: int) -> str:
            return rows.first[k] + (
                f" (and {counts[k] - 1:g} doors like it)" if counts[k] > 1 else "")

        examples, dropped = repair_training(theory.counts.batch,
                                            [evidence(np.array(c)) for c in rows.codes], describe)
        weights = noisy.likelihood if noisy else None
        for _ in range(NOISE_EM_ITERATIONS):
            result, smoothed = self._learn(theory, examples, counts, describe)
            if noisy is None:
                break
            weights, change = posterior_weights(
                theory.counts.batch.with_parameters(parameter_values(smoothed)), examples,
                noisy.likelihood, noisy.row_of, noisy.door_of, weights)
            counts = np.bincount(noisy.row_of, weights, minlength=len(rows.index))
            if change < NOISE_EM_TOLERANCE:
                break
        header = (f"% Learnt by doorlog from {training.doors} doors ({result.iterations} EM "
                  f"iterations), Laplace-smoothed with pseudo-count {self.pseudo_count:g}.\n"
                  f"{THRESHOLDS_TAG}{json.dumps(thresholds.to_dict())}\n")
        self._fitted(header + learnt_text(source, smoothed), thresholds,
                     theory.predict.with_parameters(parameter_values(smoothed)), feature_names)
        self.weights_ = {p.name: p.value for p in smoothed}
        self.n_iter_ = result.iterations
        self.summary_ = FitSummary(training.doors, result.iterations, result.log_likelihood,
                                   training.repaired(dropped), result.unsupported,
                                   len(rows.index))
        return self

    def _learn(self, theory: CompiledTheory, examples: list[dict[str, bool]],
               counts: np.ndarray, describe: Callable[[int], str]
               ) -> tuple[LearnResult, list[Parameter]]:
        """EM on the weighted distinct rows, then the smoothing (and the unsmoothed
        model kept for :meth:`impossible_unsmoothed`)."""
        result = learn(theory.program, weighted_examples(examples, counts, describe),
                       max_iter=self.max_iter, min_improvement=self.min_improvement,
                       seed=self.seed, knowledge=self.knowledge,
                       prefer=theory.counts.batch.circuit.order)
        _, disjunctions = find_parameters(theory.program.db, self.seed)
        self._learnt = theory.counts.with_parameters(
            [replace(p, value=0.0 if p.value < NOISE else p.value) for p in result.parameters])
        return result, smooth(result.parameters, disjunctions,
                              self._learnt.supports(examples, counts.astype(float)),
                              self.pseudo_count, soft_rule_counts(theory.program))

    def _checked_parameters(self) -> tuple[pathlib.Path, Thresholds]:
        """The theory's file and the thresholds; InvalidParameter for a bad argument."""
        if not isinstance(self.theory, str | pathlib.Path):
            raise InvalidParameter(f"theory must be a theory's name or a file, "
                                   f"not {self.theory!r}")
        if not _real(self.pseudo_count) or not 0 <= self.pseudo_count < np.inf:
            raise InvalidParameter(f"pseudo_count must be a number >= 0, got "
                                   f"{self.pseudo_count!r}")
        if not _integer(self.max_iter) or self.max_iter < 0:
            raise InvalidParameter(f"max_iter must be an integer >= 0, got {self.max_iter!r}")
        if not _real(self.min_improvement) or np.isnan(self.min_improvement):
            raise InvalidParameter(f"min_improvement must be a number, got "
                                   f"{self.min_improvement!r}")
        if not (self.seed is None or _integer(self.seed)):
            raise InvalidParameter(f"seed must be an integer or None, got {self.seed!r}")
        if self.knowledge not in compilers():
            raise InvalidParameter(f"knowledge must be one of {', '.join(compilers())}, got "
                                   f"{self.knowledge!r}")
        return theory_path(self.theory), _thresholds(self.thresholds)

    def _fitted(self, text: str, thresholds: Thresholds, batch: BatchQuery,
                feature_names: list[str] | None) -> None:
        self.program_text_ = text
        self.thresholds_ = thresholds
        self._batch = batch
        self.classes_ = [np.array(sorted(ACTIONS), dtype=object),
                         np.array(sorted(ACTION_POINTS), dtype=object)]
        self.n_features_in_ = len(feature_names) if feature_names else 8
        if feature_names:
            self.feature_names_in_ = np.array(feature_names, dtype=object)
        elif hasattr(self, "feature_names_in_"):
            del self.feature_names_in_

    def impossible_unsmoothed(self, X: object) -> list[bool]:
        """Whether each door's features have probability 0 under the learnt
        parameters before smoothing (the doors that smoothing rescues)."""
        if getattr(self, "_learnt", None) is None:
            raise DoorModelError("Only a model fitted in this session knows its unsmoothed "
                                 "parameters")
        table, _ = as_table(X, require_labels=False)
        codes = feature_codes(table.boxes, self.thresholds_)
        first, inverse, _ = distinct_rows(codes)
        flags = self._learnt.impossible([evidence(codes[i]) for i in first])
        return [flags[k] for k in inverse]

    # --- a learnt model ----------------------------------------------------------

    @classmethod
    def from_file(cls, path: str | pathlib.Path,
                  thresholds: Thresholds | None = None) -> DoorModel:
        """A learnt model file (``doorlog learn ... -o FILE``), ready to predict; its
        own thresholds are used unless ``thresholds`` overrides them."""
        try:
            text = pathlib.Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise InvalidFileError(f"Cannot read model file {path}: {error}") from None
        model = cls(theory=str(path), thresholds=thresholds)
        model._fitted(text, thresholds or _embedded_thresholds(text),
                      model_batch(text, str(path), model.knowledge), None)
        model.weights_, model.n_iter_, model.summary_ = {}, 0, None
        return model

    def save(self, path: str | pathlib.Path) -> None:
        """Write the learnt program (all at once, never half a file)."""
        from doorlog.files import write_atomically

        self._check_fitted()
        write_atomically(path, self.program_text_)

    def __getstate__(self) -> dict[str, object]:
        """Pickled without its circuits: they are rebuilt from the learnt program."""
        state = dict(self.__dict__)
        state.pop("_batch", None)
        state.pop("_learnt", None)
        return state

    def _check_fitted(self) -> None:
        if not hasattr(self, "program_text_"):
            raise not_fitted(self)

    def _predictor(self) -> BatchQuery:
        self._check_fitted()
        if getattr(self, "_batch", None) is None:
            self._batch = model_batch(self.program_text_, "<unpickled door model>",
                                       self.knowledge)
        return self._batch

    # --- prediction --------------------------------------------------------------

    def answer(self, X: object, box_sigma: object = None) -> DoorAnswers:
        """Every door's MAP action, its MAP action point given that action, and the
        probabilities behind them (labels in ``X``, if any, are not looked at).

        ``box_sigma`` the detector's noise for these doors (None: the model's
        ``box_sigma``; 0: exact boxes); under noise the answers are exact
        conditional probabilities given the boxes as virtual evidence
        (:mod:`doorlog.door.soft`), and a door without noise gets the
        hard-evidence answers (one-hot evidence on its features).
        """
        batch = self._predictor()
        table, _ = as_table(X, require_labels=False)
        sigmas = door_sigmas(table, NoiseModel.parse(
            self.box_sigma if box_sigma is None else box_sigma))
        noisy = sigmas.any(axis=1)
        codes = feature_codes(table.boxes[~noisy], self.thresholds_)
        first, inverse, _ = distinct_rows(codes)
        exact = np.flatnonzero(~noisy)
        answers = hard_answers(batch, codes[first],
                                lambda k: table.names.where(int(exact[first[k]])))
        rows = np.zeros(len(table), dtype=np.int64)
        rows[exact] = inverse
        if noisy.any():
            likelihood = self.feature_distribution(table.take(np.flatnonzero(noisy).tolist()),
                                                   sigmas[noisy])
            distinct, inverse = np.unique(likelihood, axis=0, return_inverse=True)
            rows[noisy] = len(first) + inverse.reshape(-1)
            answers = concatenated(answers, soft_answers(batch, distinct, lambda codes: (
                hard_answers(batch, codes, lambda k: "a door's most probable features"))))
        return DoorAnswers(table.ids, rows, answers)

    def explain(self, X: object, box_sigma: object = None) -> list[Explanation]:
        """Each door's :class:`~doorlog.door.explain.Explanation` (features, handle
        kind, weights of evidence, the rules behind the action point);
        ``box_sigma`` as in :meth:`answer`."""
        table, _ = as_table(X, require_labels=False)
        sigmas = door_sigmas(table, NoiseModel.parse(
            self.box_sigma if box_sigma is None else box_sigma))
        likelihood = self.feature_distribution(table, sigmas) if sigmas.any() else None
        return explain(self, table, likelihood, self.answer(table, box_sigma))

    def feature_distribution(self, X: object, sigmas: np.ndarray | None = None) -> np.ndarray:
        """``(n, 405)``: each door's distribution over the feature combinations
        (:data:`~doorlog.door.noise.COMBINATIONS`) under the model's noise, or
        under ``sigmas`` ``(n, 8)`` pixels (:func:`~doorlog.door.noise.feature_distribution`,
        seeded by the model's ``seed``)."""
        self._check_fitted()
        table, _ = as_table(X, require_labels=False)
        if sigmas is None:
            sigmas = door_sigmas(table, NoiseModel.parse(self.box_sigma))
        return feature_distribution(table.boxes, sigmas, self.thresholds_, seed=self.seed or 0)

    def predict_doors(self, X: object, box_sigma: object = None) -> list[Prediction]:
        """:meth:`answer`, as one :class:`Prediction` per door."""
        return self.answer(X, box_sigma).predictions()

    def predict(self, X: object, box_sigma: object = None) -> np.ndarray:
        """``(n, 2)`` array: each door's MAP action, then its MAP action point given
        that action (the paper's protocol; the argmax of
        ``predict_proba(X, point="given_action")``); ``box_sigma`` as in :meth:`answer`."""
        return self.answer(X, box_sigma).labels()

    def predict_proba(self, X: object, point: str = "marginal",
                      box_sigma: object = None) -> list[np.ndarray]:
        """``[P(action), P(action point)]``, arrays of shape ``(n, 8)`` and ``(n, 5)``,
        columns in ``classes_`` order, as scikit-learn's ``MultiOutputClassifier``.

        ``point="marginal"`` (the default) gives P(point | features), the action
        summed out -- the probabilities that go with the features alone, for
        ``log_loss`` and calibration; ``"given_action"`` gives P(point |
        features, the MAP action), the paper's second step, whose argmax is
        ``predict``'s action point.  ``box_sigma`` as in :meth:`answer`.
        """
        if point not in POINT_PROBABILITIES:
            raise InvalidParameter(f"point must be one of {', '.join(POINT_PROBABILITIES)}, "
                                   f"got {point!r}")
        answers = self.answer(X, box_sigma)
        points = answers.point_marginal if point == "marginal" else answers.point_given_action
        return [answers.action_proba[:, _sorted_order(ACTIONS)],
                points[:, _sorted_order(ACTION_POINTS)]]

    def score_tasks(self, X: object, y: object = None,
                    box_sigma: object = None) -> dict[str, float]:
        """Accuracy of each task: ``{"action": ..., "action_point": ...}``."""
        table, _ = as_table(X, y, require_labels=True)
        predicted = self.answer(table, box_sigma).labels()
        return {"action": float(np.mean(predicted[:, 0] == np.array(table.actions, object))),
                "action_point": float(np.mean(predicted[:, 1]
                                              == np.array(table.points, object)))}

    def score(self, X: object, y: object = None) -> float:
        """The mean of the two tasks' accuracies (scikit-learn's default score for
        ``cross_val_score`` and ``GridSearchCV``; see :meth:`score_tasks`)."""
        return float(np.mean(list(self.score_tasks(X, y).values())))


# --- small helpers ---------------------------------------------------------------

def _sorted_order(classes: tuple[str, ...]) -> list[int]:
    """Column order that puts ``classes`` in ``classes_``'s (sorted) order."""
    return sorted(range(len(classes)), key=classes.__getitem__)


def _real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _integer(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _thresholds(value: object) -> Thresholds:
    if value is None:
        return Thresholds()
    if isinstance(value, Thresholds):
        return value
    if isinstance(value, str | pathlib.Path):
        return Thresholds.from_file(value)
    if isinstance(value, Mapping):
        try:
            return Thresholds(**{k: tuple(v) for k, v in value.items()})
        except TypeError as error:
            raise ThresholdsError(f"thresholds: {error}") from None
    raise InvalidParameter(f"thresholds must be a Thresholds, a dict of cut lists, a JSON "
                           f"file or None, not {value!r}")


def _embedded_thresholds(text: str) -> Thresholds:
    for line in text.splitlines():
        if line.startswith(THRESHOLDS_TAG):
            try:
                data = json.loads(line[len(THRESHOLDS_TAG):])
                return Thresholds(**{k: tuple(v) for k, v in data.items()})
            except (ValueError, TypeError) as error:
                raise InvalidFileError(f"Bad thresholds line in the model file: {error}") \
                    from None
    return Thresholds()
