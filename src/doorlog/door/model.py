"""The relational door model: a ProbLog theory, learnt from doors, asked about doors.

``DoorModel(theory="door").fit(rows).predict(rows)`` is the scikit-learn-style
face of the pipeline the paper describes: each door's two boxes become the
five discretised features (:mod:`doorlog.door.features`), EM learns the
theory's ``t(_)`` parameters from the labelled training doors
(:func:`doorlog.lfi.learn`), and a test door's MAP action and then its MAP
action point *for that action* come from exact inference.  Prediction answers
every door in one batched pass (:class:`doorlog.batch.BatchQuery`).  The
circuits do not depend on the doors or the learnt values, so a model's
:class:`TheoryCache` grounds and compiles each theory's once and every fit
only reweights them.

Two remedies keep every door answerable; both are counted, never silent:

- **Laplace smoothing.**  Maximum likelihood gives a feature value that no
  training door of an action showed probability 0, so one unseen value would
  make a test door impossible.  After EM every learnt annotated disjunction
  with ``K`` learnable heads, learnt values ``p_k`` and support ``n`` (the
  expected number of training doors in which its body holds, EM's own
  denominator) becomes ``(n p_k + a) / (n + K a)`` with pseudo-count
  ``a = PSEUDO_COUNT = 1``; a single learnable fact or rule is a two-headed
  case.  A CPT whose body no training door reached (``n = 0``) becomes uniform.
- **Unobserving contradicted features.**  Smoothing cannot reopen what a hard
  rule closes (a ``square`` handle under ``action(down)`` in the paper's
  theory is not a head at all), so a door whose evidence still has
  probability 0 -- a test door under the learnt model, or a training door
  under the theory with its labels -- is given the smallest set of features
  to leave unobserved that makes it possible; of several such sets of that
  size, the first in the order of ``FEATURES``.  The reasoning is the
  detector's: a box measurement that the background knowledge rules out is
  taken to be a misreading, and is marginalised out rather than believed.
  Labels are never dropped.

Ties between equally probable classes (within ``TIE_TOLERANCE``) go to the
class listed first in ``ACTIONS`` / ``ACTION_POINTS``, the paper's order.
"""

from __future__ import annotations

import copy
import itertools
import json
import pathlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.door.data import ACTION_POINTS, ACTIONS, Door, doors_from_rows
from doorlog.door.features import FEATURE_VALUES, FEATURES, Thresholds, evidence_atoms
from doorlog.errors import DoorlogError, InvalidFileError
from doorlog.lfi import learn
from doorlog.lfi.parameters import Disjunction, Parameter, find_parameters, learnt_text
from doorlog.program import Program

PSEUDO_COUNT = 1.0
"""Laplace's add-one: every head of a learnt CPT counts one imaginary door."""

TIE_TOLERANCE = 1e-12
"""Probabilities closer than this are a tie (the earlier class wins)."""

THEORIES: tuple[str, ...] = ("door", "door_paper")
"""The theories shipped with the package, by name (``door`` is the default)."""

THRESHOLDS_TAG = "% doorlog-thresholds: "
"""A learnt model file names the discretiser thresholds it was learnt with."""

FEATURE_ATOMS: tuple[str, ...] = tuple(
    f"{name}({value})" for name, values in FEATURE_VALUES.items() for value in values)
ACTION_ATOMS: tuple[str, ...] = tuple(f"action({a})" for a in ACTIONS)
POINT_ATOMS: tuple[str, ...] = tuple(f"action_point({p})" for p in ACTION_POINTS)


class TheoryNotFound(DoorlogError):
    """A theory that is neither a readable file nor a shipped theory's name."""


def theory_path(theory: str | pathlib.Path) -> pathlib.Path:
    """The file of a theory given as a path, or as a shipped name (``door``,
    ``door_paper``, ``door.pl``, ``theories/door.pl``) when no such file exists.

    Shipped theories live inside the package, so an installed doorlog finds
    them from any working directory.
    """
    path = pathlib.Path(theory)
    if path.is_file():
        return path
    name = path.name[:-3] if path.name.endswith(".pl") else path.name
    if name in THEORIES:
        return pathlib.Path(str(resources.files("doorlog") / "theories" / f"{name}.pl"))
    raise TheoryNotFound(f"no theory file {theory} (shipped theories: {', '.join(THEORIES)})")


@dataclass(frozen=True)
class Prediction:
    """One door's answer: MAP action, then MAP action point for that action."""

    door_id: str
    action: str
    action_probabilities: dict[str, float]
    action_point: str
    point_probabilities: dict[str, float]
    unobserved: tuple[str, ...] = ()
    """Features the remedy left unobserved (empty for an ordinary door)."""

    def to_dict(self) -> dict[str, object]:
        return {"id": self.door_id, "action": self.action,
                "action_probabilities": self.action_probabilities,
                "action_point": self.action_point,
                "point_probabilities": self.point_probabilities,
                "unobserved_features": list(self.unobserved)}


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


class DoorModel:
    """A door theory with learnable parameters, as a scikit-learn-style estimator.

    ``rows`` everywhere may be :class:`Door` objects, dicts keyed by the CSV
    columns of ``data/doors.csv``, or a pandas DataFrame with those columns.
    """

    def __init__(self, theory: str | pathlib.Path = "door", *,
                 thresholds: Thresholds | None = None, pseudo_count: float = PSEUDO_COUNT,
                 max_iter: int = 1000, min_improvement: float = 1e-10, seed: int = 0,
                 knowledge: str = "bdd", theories: TheoryCache | None = None):
        if pseudo_count < 0:
            raise ValueError(f"pseudo_count must be >= 0, got {pseudo_count}")
        self.theory = theory
        self.thresholds = thresholds or Thresholds()
        self.pseudo_count = pseudo_count
        self.max_iter = max_iter
        self.min_improvement = min_improvement
        self.seed = seed
        self.knowledge = knowledge
        self.theories = TheoryCache() if theories is None else theories
        """The theories this model has built (shared with the models given the same)."""
        self.program_text: str | None = None
        self.weights: dict[str, float] = {}
        """The learnt, smoothed parameters by clause (``fit`` only)."""
        self.summary: FitSummary | None = None
        self._batch: BatchQuery | None = None
        self._learnt: _LearntCounts | None = None

    # --- learning ----------------------------------------------------------------

    def fit(self, rows) -> DoorModel:
        """Learn the theory's parameters from labelled doors, then smooth them."""
        doors = as_doors(rows, require_labels=True)
        if not doors:
            raise DoorlogError("No training doors to learn from")
        path = theory_path(self.theory)
        source = path.read_text(encoding="utf-8")
        theory = self.theories.theory(path, source, self.seed, self.knowledge)
        program = theory.program
        examples = [dict(evidence_atoms(d, self.thresholds, with_labels=True)) for d in doors]
        examples, repaired = _repair_training(theory.counts.batch, doors, examples)
        result = learn(program, examples, **self._learn_options(),
                       prefer=theory.counts.batch.circuit.order)
        _, disjunctions = find_parameters(program.db, self.seed)
        learnt = result.parameters
        self._learnt = theory.counts.with_parameters(learnt)
        smoothed = smooth(learnt, disjunctions, self._learnt.supports(examples),
                          self.pseudo_count, soft_rule_counts(program))
        header = (f"% Learnt by doorlog from {len(doors)} doors ({result.iterations} EM "
                  f"iterations), Laplace-smoothed with pseudo-count {self.pseudo_count:g}.\n"
                  f"{THRESHOLDS_TAG}{json.dumps(self.thresholds.to_dict())}\n")
        self.program_text = header + learnt_text(source, smoothed)
        self._batch = theory.predict.with_parameters(_values(smoothed))
        self.weights = {p.name: p.value for p in smoothed}
        self.summary = FitSummary(len(doors), result.iterations, result.log_likelihood,
                                  repaired, result.unsupported)
        return self

    def impossible_unsmoothed(self, rows) -> list[bool]:
        """Whether each door's features have probability 0 under the learnt
        parameters before smoothing (the doors that smoothing rescues)."""
        if self._learnt is None:
            raise DoorlogError("Only a model fitted in this session knows its unsmoothed "
                               "parameters")
        doors = as_doors(rows, require_labels=False)
        return self._learnt.impossible([dict(evidence_atoms(d, self.thresholds))
                                        for d in doors])

    def _learn_options(self) -> dict[str, object]:
        return {"max_iter": self.max_iter, "min_improvement": self.min_improvement,
                "seed": self.seed, "knowledge": self.knowledge}

    # --- a learnt model ----------------------------------------------------------

    @classmethod
    def from_file(cls, path: str | pathlib.Path,
                  thresholds: Thresholds | None = None) -> DoorModel:
        """A learnt model file (``doorlog learn ... -o FILE``); its own thresholds
        are used unless ``thresholds`` overrides them."""
        try:
            text = pathlib.Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise InvalidFileError(f"Cannot read model file {path}: {error}") from None
        model = cls(theory=path, thresholds=thresholds or _embedded_thresholds(text))
        model.program_text = text
        model._batch = _predict_batch(Program.from_string(text, name=str(path)), model.knowledge)
        return model

    # --- prediction --------------------------------------------------------------

    def predict_doors(self, rows) -> list[Prediction]:
        """MAP action, then MAP action point given that action and the features."""
        if self._batch is None:
            raise DoorlogError("The model is not fitted: call fit() or DoorModel.from_file()")
        doors = as_doors(rows, require_labels=False)
        if not doors:
            return []
        evidence = [dict(evidence_atoms(d, self.thresholds)) for d in doors]
        evidence, dropped, first = make_possible(self._batch, evidence)
        actions = first[:, :len(ACTIONS)]
        best = [_argmax(row) for row in actions]
        given = [row | {a: i == b for i, a in enumerate(ACTION_ATOMS)}
                 for row, b in zip(evidence, best, strict=True)]
        points = self._batch.probabilities(given)[:, len(ACTIONS):]
        return [Prediction(door.id, ACTIONS[b], _named(ACTIONS, a_row),
                           ACTION_POINTS[_argmax(p_row)], _named(ACTION_POINTS, p_row),
                           features)
                for door, b, a_row, p_row, features
                in zip(doors, best, actions, points, dropped, strict=True)]

    def predict(self, rows) -> list[tuple[str, str]]:
        """(action, action point) for each door."""
        return [(p.action, p.action_point) for p in self.predict_doors(rows)]

    def predict_proba(self, rows) -> tuple[np.ndarray, np.ndarray]:
        """P(action | features) in ``ACTIONS`` order, and P(point | MAP action,
        features) in ``ACTION_POINTS`` order: two arrays, one row per door."""
        predictions = self.predict_doors(rows)
        actions = np.array([[p.action_probabilities[a] for a in ACTIONS] for p in predictions])
        points = np.array([[p.point_probabilities[q] for q in ACTION_POINTS]
                           for p in predictions])
        return actions.reshape(-1, len(ACTIONS)), points.reshape(-1, len(ACTION_POINTS))

    classes_ = ACTIONS
    point_classes_ = ACTION_POINTS

    def save(self, path: str | pathlib.Path) -> None:
        """Write the learnt program (all at once, never half a file)."""
        from doorlog.files import write_atomically

        if self.program_text is None:
            raise DoorlogError("The model is not fitted: nothing to save")
        write_atomically(path, self.program_text)


# --- rows -----------------------------------------------------------------------

def as_doors(rows, require_labels: bool) -> list[Door]:
    """Doors from Door objects, dicts of CSV columns, or a pandas DataFrame."""
    if hasattr(rows, "to_dict") and hasattr(rows, "columns"):
        rows = rows.to_dict("records")
    rows = list(rows)
    if rows and all(isinstance(r, Door) for r in rows):
        if require_labels:
            for door in rows:
                if door.action is None or door.action_point is None:
                    raise DoorlogError(f"Door {door.id} has no labels to learn from")
        return rows
    return doors_from_rows(rows, require_labels=require_labels)


# --- the impossible-door remedy -------------------------------------------------

def _repair_training(batch: BatchQuery, doors: Sequence[Door],
                     examples: list[dict[str, bool]]):
    """Leave out the features that make a training door impossible under the
    theory (``batch`` has EM's start values, so only hard rules can close a
    door).  EM never makes a possible door impossible, so this check, before
    EM runs, finds every door that EM would have to leave out."""
    fixed, dropped, _ = make_possible(batch, examples)
    repaired = {door.id: features for door, features in zip(doors, dropped, strict=True)
                if features}
    kept = [{atom: value for atom, value in row.items() if value is not None}
            for row in fixed]
    return kept, repaired


def make_possible(batch: BatchQuery, rows: Sequence[Mapping[str, bool]]):
    """Each row, with the fewest features unobserved (set to None) that give it a
    probability above 0.  Returns (rows, features dropped per row, the batch's
    probabilities for the returned rows).

    Sets are tried by size, one batch per size for the rows still impossible:
    most rows need one feature dropped, so the larger sets are rarely evaluated.
    """
    rows = [dict(row) for row in rows]
    dropped: list[tuple[str, ...]] = [() for _ in rows]
    answers = batch.probabilities(rows)
    impossible = [i for i, p in enumerate(answers) if np.isnan(p).any()]
    for size in range(1, len(FEATURES) + 1):
        if not impossible:
            return rows, dropped, answers
        choices = list(itertools.combinations(FEATURES, size))
        variants = [_unobserve(rows[i], c) for i in impossible for c in choices]
        variant_answers = batch.probabilities(variants)
        possible = ~np.isnan(variant_answers).any(axis=1).reshape(len(impossible), -1)
        for k, i in enumerate(impossible):
            if possible[k].any():
                first = int(np.argmax(possible[k]))
                rows[i], dropped[i] = variants[k * len(choices) + first], choices[first]
                answers[i] = variant_answers[k * len(choices) + first]
        impossible = [i for k, i in enumerate(impossible) if not possible[k].any()]
    if impossible:
        raise DoorlogError(f"Door row {impossible[0] + 1} is impossible under the theory even "
                           "with no feature observed (its labels contradict it)")
    return rows, dropped, answers


def _unobserve(row: Mapping[str, bool], features: Iterable[str]) -> dict[str, bool | None]:
    names = set(features)
    return {atom: (None if atom.split("(", 1)[0] in names else value)
            for atom, value in row.items()}


# --- smoothing --------------------------------------------------------------------

class _LearntCounts:
    """The theory's supports query, compiled once: at some parameter values it
    gives the supports of the learnt clauses and tells which doors it finds
    impossible.

    A clause's support is the expected number of training doors in which its
    body holds (an auxiliary atom per distinct body is queried).  Bodies are
    taken as written: exact for ground clauses, as all door theories are.
    """

    def __init__(self, source: str, parameters: list[Parameter], knowledge: str):
        bodies: dict[str, list[int]] = {}
        for p in parameters:
            bodies.setdefault(str(p.clause.body), []).append(p.clause.index)
        self._always = [i for i in bodies.pop("true", [])]
        self._rules = [(f"'$doorlog_support'({n})", body, indices)
                       for n, (body, indices) in enumerate(bodies.items())]
        program = Program.from_string(
            source + "\n" + "".join(f"{head} :- {body}.\n" for head, body, _ in self._rules))
        queries = [ACTION_ATOMS[0]] + [head for head, _, _ in self._rules]
        self.batch = BatchQuery(program, queries, FEATURE_ATOMS + ACTION_ATOMS + POINT_ATOMS,
                                knowledge, learnable=_values(parameters))

    def with_parameters(self, parameters: list[Parameter]) -> _LearntCounts:
        counts = copy.copy(self)
        counts.batch = self.batch.with_parameters(_values(parameters))
        return counts

    def supports(self, examples: list[dict[str, bool]]) -> dict[int, float]:
        support = dict.fromkeys(self._always, float(len(examples)))
        totals = np.nansum(self.batch.probabilities(examples), axis=0)[1:]
        for (_, _, indices), total in zip(self._rules, totals, strict=True):
            support.update(dict.fromkeys(indices, float(total)))
        return support

    def impossible(self, rows: list[dict[str, bool]]) -> list[bool]:
        if not rows:
            return []
        return [bool(flag) for flag in np.isnan(self.batch.probabilities(rows)).any(axis=1)]


@dataclass(frozen=True)
class _Theory:
    """A theory, parsed, and its queries ground and compiled at EM's start
    values.  They do not depend on the doors, so a :class:`TheoryCache` builds
    them once per theory, and a fit reweights them instead of parsing, grounding and
    compiling its learnt and smoothed programs."""

    program: Program
    counts: _LearntCounts
    """The training-door check; reweighted, the learnt model's supports."""
    predict: BatchQuery
    """Reweighted, the smoothed model's predictions."""


class TheoryCache:
    """Theories ground and compiled, by (theory text, seed, knowledge compiler).

    Each :class:`DoorModel` has its own by default; models given one cache
    (the splits of an experiment) build each theory once between them.
    """

    def __init__(self) -> None:
        self._theories: dict[tuple[str, int, str], _Theory] = {}

    def theory(self, path: pathlib.Path, source: str, seed: int, knowledge: str) -> _Theory:
        key = (source, seed, knowledge)
        if key not in self._theories:
            program = Program.from_file(path)
            parameters = list(find_parameters(program.db, seed)[0].values())
            counts = _LearntCounts(source, parameters, knowledge)
            self._theories[key] = _Theory(program, counts, _predict_batch(
                program, knowledge, counts.batch.circuit.order, _values(parameters)))
        return self._theories[key]


def _predict_batch(program: Program, knowledge: str, prefer: str | None = None,
                   learnable: Mapping[int, float] | None = None) -> BatchQuery:
    """P(action), P(action point) given the features and, optionally, the action."""
    return BatchQuery(program, ACTION_ATOMS + POINT_ATOMS, FEATURE_ATOMS + ACTION_ATOMS,
                      knowledge, prefer, learnable)


def _values(parameters: Iterable[Parameter]) -> dict[int, float]:
    return {p.clause.index: p.value for p in parameters}


def soft_rule_counts(program: Program) -> dict[tuple[str, str], float]:
    """The theory's ``pseudo_count(Head, Body, N)`` facts: N extra imaginary
    doors for ``Head`` in the CPT whose body is ``Body`` (a soft rule)."""
    counts = {}
    for clause in program.db.clauses:
        head = clause.head
        if getattr(head, "functor", None) == "pseudo_count" and len(head.args) == 3:
            atom, body, number = head.args
            try:
                counts[(str(atom), str(body))] = float(str(number))
            except ValueError:
                raise DoorlogError(f"pseudo_count/3 needs a number, not {number}",
                                   clause.location) from None
    return counts


def smooth(parameters: list[Parameter], disjunctions: Mapping[int, Disjunction],
           support: Mapping[int, float], pseudo_count: float,
           soft_rules: Mapping[tuple[str, str], float] | None = None) -> list[Parameter]:
    """Smoothed copies of learnt parameters: each head's expected count plus
    ``pseudo_count`` plus its soft-rule pseudo-count, normalised (the posterior
    mean under a Dirichlet prior; see the module docstring)."""
    extra = soft_rules or {}

    def prior(p: Parameter) -> float:
        return pseudo_count + extra.get((str(p.clause.head), str(p.clause.body)), 0.0)

    by_index = {p.clause.index: p for p in parameters}
    result = {}
    for p in parameters:
        if p.disjunction is None:
            n = support.get(p.clause.index, 0.0)
            total = n + prior(p) + pseudo_count
            result[p.clause.index] = (n * p.value + prior(p)) / total if total else p.value
    for disjunction in disjunctions.values():
        heads = [by_index[c.index] for c in disjunction.heads if c.index in by_index]
        room = max(0.0, 1.0 - disjunction.fixed_mass)
        n = support.get(heads[0].clause.index, 0.0)
        learnt = sum(p.value for p in heads)
        total = n + sum(prior(p) for p in heads)
        for p in heads:
            share = p.value / learnt if learnt > 0 else 1 / len(heads)
            result[p.clause.index] = room * ((n * share + prior(p)) / total
                                             if total else share)
    return [replace(p, value=result[p.clause.index]) for p in parameters]


# --- small helpers ---------------------------------------------------------------

def _argmax(values: np.ndarray) -> int:
    """Index of the largest value; the first of a tie (within TIE_TOLERANCE)."""
    top = float(np.max(values))
    return int(np.flatnonzero(values >= top - TIE_TOLERANCE)[0])


def _named(names: Sequence[str], values: np.ndarray) -> dict[str, float]:
    return {name: float(value) for name, value in zip(names, values, strict=True)}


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
