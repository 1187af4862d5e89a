"""Why a door model predicts what it does, in terms a robot operator can read.

For each door (``DoorModel.explain``): its features (with their
probabilities under the detector's noise), the posterior over the hidden
handle kind (for theories that have one, as ``door.pl``), the two most
probable actions and each feature's weight of evidence between them, and the
background rules that decided the action point.

Weight of evidence, as Naive-Bayes explanations give it: feature ``f`` with
observed value ``v`` weighs ``log P(f = v | a1) / P(f = v | a2)`` nats for
``a1`` over ``a2``; under noise ``v`` is uncertain and the weight is
``log sum_v m(v) P(f = v | a1) / sum_v m(v) P(f = v | a2)`` with ``m`` the
feature's distribution under the noise.  The posterior log-odds of ``a1``
over ``a2`` is their prior log-odds plus the weights, exactly, when the
features are independent given the action; the theories couple them (the
knob's direction reads ``x_pos``; features share the hidden kind), and the
difference is reported as ``interaction`` rather than hidden.  The deciding
feature is the one with the largest weight for ``a1``.

A rule decided the action point when its body holds: each clause for
``action_point/1`` (and for the predicates its bodies call, as
``door_paper.pl``'s ``center_point``, when they are rules without a
probability) is listed with the probability of its
body given the door and its predicted action, most probable first.

All numbers are exact conditional queries on the model's compiled circuits
(:class:`~doorlog.batch.BatchQuery`), under noise with the detection as
virtual evidence (:mod:`doorlog.door.soft`).  Not given: the most probable
explanation under noise (see ``_mpe``).
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.door.counting import evidence
from doorlog.door.data import ACTION_POINTS, ACTIONS
from doorlog.door.features import FEATURE_VALUES, FEATURES, feature_codes
from doorlog.door.noise import COMBINATIONS, marginals_of
from doorlog.door.supports import ACTION_ATOMS, FEATURE_ATOMS, POINT_ATOMS, atom_text, one_hot
from doorlog.program import Program
from doorlog.terms import is_ground

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from doorlog.door.answers import DoorAnswers
    from doorlog.door.data import DoorTable
    from doorlog.door.model import DoorModel

RULE_THRESHOLD = 0.5
"""A rule is listed as deciding when its body holds with at least this probability."""

__all__ = ["Explanation", "RuleUse", "explain"]


@dataclass(frozen=True)
class RuleUse:
    rule: str
    probability: float
    """P(the rule's body | the door, its predicted action)."""


@dataclass(frozen=True)
class Explanation:
    """One door's explanation (see the module docstring)."""

    door_id: str
    features: dict[str, dict[str, float]]
    """Feature -> value -> probability (1 for the observed value without noise)."""
    kind: dict[str, float] | None
    """P(handle kind | the door's features), or None for a theory without kinds."""
    actions: tuple[tuple[str, float], tuple[str, float]]
    """The two most probable actions and their probabilities."""
    weights: dict[str, float]
    """Feature -> weight of evidence for actions[0] over actions[1], in nats."""
    prior_log_odds: float
    interaction: float
    """Posterior log-odds minus prior log-odds minus the summed weights."""
    action_point: str
    point_probability: float
    point_rules: list[RuleUse]
    unobserved: tuple[str, ...] = ()
    mpe: MostProbable | None = field(default=None)
    """The most probable explanation of the features (None under noise: see ``_mpe``)."""

    @property
    def deciding_feature(self) -> str:
        return max(self.weights, key=self.weights.__getitem__)

    def value(self, feature: str) -> str:
        """The feature's most probable value."""
        values = self.features[feature]
        return max(values, key=values.__getitem__)

    def to_dict(self) -> dict[str, object]:
        return {"id": self.door_id, "features": self.features, "kind": self.kind,
                "actions": [{"action": a, "probability": p} for a, p in self.actions],
                "weights_of_evidence": self.weights, "prior_log_odds": self.prior_log_odds,
                "interaction": self.interaction, "deciding_feature": self.deciding_feature,
                "action_point": self.action_point, "point_probability": self.point_probability,
                "point_rules": [{"rule": r.rule, "probability": r.probability}
                                for r in self.point_rules],
                "unobserved_features": list(self.unobserved),
                "mpe": None if self.mpe is None else {"values": self.mpe.values,
                                                      "probability": self.mpe.probability}}

    def text(self) -> str:
        (a1, p1), (a2, p2) = self.actions
        lines = [f"door {self.door_id}: {a1} ({p1:.3f}), then {a2} ({p2:.3f})", "features:"]
        for feature in FEATURES:
            shown = ", ".join(f"{v} {p:.2f}" for v, p in sorted(
                self.features[feature].items(), key=lambda item: -item[1]) if p > 0.005)
            lines.append(f"  {feature:<13}{shown:<40} weight {self.weights[feature]:+.2f} "
                         f"nats for {a1} over {a2}")
        lines.append(f"  prior log-odds {self.prior_log_odds:+.2f}, interaction "
                     f"{self.interaction:+.2f}; deciding feature: {self.deciding_feature}")
        if self.kind is not None:
            lines.append("handle kind: " + ", ".join(
                f"{k} {p:.3f}" for k, p in sorted(self.kind.items(), key=lambda i: -i[1])))
        lines.append(f"action point: {self.action_point} ({self.point_probability:.3f}), by:")
        lines += [f"  {r.rule}   [{r.probability:.2f}]" for r in self.point_rules]
        if self.mpe is not None:
            lines.append("most probable explanation: " + ", ".join(
                f"{k} {v}" for k, v in self.mpe.values.items())
                + f" ({self.mpe.probability:.3f} together)")
        if self.unobserved:
            lines.append(f"answered with {', '.join(self.unobserved)} unobserved")
        return "\n".join(lines) + "\n"

    def _repr_html_(self) -> str:
        (a1, _), (a2, _) = self.actions
        rows = "".join(
            f"<tr><td>{f}</td><td>{html.escape(self.value(f))}</td>"
            f"<td>{max(self.features[f].values()):.2f}</td><td>{self.weights[f]:+.2f}</td></tr>"
            for f in FEATURES)
        rules = "".join(f"<li><code>{html.escape(r.rule)}</code> ({r.probability:.2f})</li>"
                        for r in self.point_rules)
        return (f"<p><b>{html.escape(self.door_id)}</b>: {a1} {self.actions[0][1]:.3f}, "
                f"{a2} {self.actions[1][1]:.3f}</p><table><tr><th>feature</th><th>value</th>"
                f"<th>P</th><th>weight for {a1} over {a2}</th></tr>{rows}</table>"
                f"<p>action point {self.action_point}, by:</p><ul>{rules}</ul>")

    def plot(self, axis: Axes | None = None) -> Axes:
        """A bar chart of the weights of evidence (needs matplotlib); returns the axis."""
        from doorlog.door.plotting import require_matplotlib

        require_matplotlib()
        from matplotlib import pyplot

        axis = axis or pyplot.figure(figsize=(5, 2.6)).gca()
        values = [self.weights[f] for f in FEATURES]
        axis.barh(FEATURES, values, color=["tab:green" if v > 0 else "tab:red" for v in values])
        axis.axvline(0, color="black", linewidth=0.8)
        axis.set_xlabel(f"nats for {self.actions[0][0]} over {self.actions[1][0]}")
        return axis


def explain(model: DoorModel, table: DoorTable, likelihood: np.ndarray | None,
            answers: DoorAnswers) -> list[Explanation]:
    """The explanations of ``table``'s doors given their answers (``DoorAnswers``),
    with ``likelihood`` ``(n, 405)`` for noisy doors (None: no door is noisy)."""
    program = Program.from_string(model.program_text_)
    batch = model._predictor()
    given_action = _feature_given_action(batch)
    kinds = _theory_kinds(program)
    kind_batch = _kind_batch(program, kinds, model.knowledge)
    rules, rule_batch = _point_rules(program, model.program_text_, model.knowledge)
    hidden = [*(atom_text("kind", k) for k in kinds), *ACTION_ATOMS, *POINT_ATOMS]
    joint = BatchQuery(program, [], [*FEATURE_ATOMS, *hidden], model.knowledge)
    result = []
    for i in range(len(table)):
        door = _door_evidence(table, model, likelihood, answers, i)
        proba = answers.action_proba[i]
        top = np.argsort(-proba, kind="stable")[:2]
        a1, a2 = int(top[0]), int(top[1])
        marginals = _marginals(door)
        weights = {f: float(np.log(marginals[f] @ given_action[f][a1])
                            - np.log(marginals[f] @ given_action[f][a2])) for f in FEATURES}
        prior = given_action["prior"]
        prior_odds = float(np.log(prior[a1] / prior[a2]))
        interaction = float(np.log(proba[a1] / proba[a2]) - prior_odds - sum(weights.values()))
        action = one_hot("action", ACTIONS, ACTIONS[a1])
        rule_p = _posterior(rule_batch, door, action)
        point = ACTION_POINTS[answers.point[i]]
        result.append(Explanation(
            table.ids[i],
            {f: dict(zip(FEATURE_VALUES[f], map(float, marginals[f]), strict=True))
             for f in FEATURES},
            None if kind_batch is None else dict(zip(
                kinds, map(float, _posterior(kind_batch, door, {})), strict=True)),
            ((ACTIONS[a1], float(proba[a1])), (ACTIONS[a2], float(proba[a2]))),
            weights, prior_odds, interaction if math.isfinite(interaction) else float("nan"),
            point, float(answers.point_given_action[i][answers.point[i]]),
            sorted([RuleUse(text, float(p)) for (text, head), p in zip(rules, rule_p, strict=True)
                    if p >= RULE_THRESHOLD and head in (atom_text("action_point", point), None)],
                   key=lambda r: -round(r.probability, 9)),  # ties: clause order
            tuple(answers.unobserved[i]),
            _mpe(program, joint, door, hidden, model.knowledge)))
    return result


@dataclass
class MostProbable:
    """The likeliest joint value of a door's hidden atoms given its features."""

    values: dict[str, str]
    """Predicate -> value: ``kind`` (where the theory has one), ``action``, ``action_point``."""
    probability: float
    """P(these values together | the door's features)."""


def _mpe(program: Program, joint: BatchQuery, door, hidden: list[str],
         knowledge: str) -> MostProbable | None:
    """The engine's MPE (``Program.mpe``) over the ``hidden`` atoms, given the
    observed features, with the probability of its values together (from
    ``joint``, whose observable atoms are the features and the hidden atoms).
    It may differ from the separate most probable action and point: it is the
    best joint world.  Under noise the door's evidence is a likelihood over
    feature combinations, whose MPE needs the virtual-evidence program compiled
    whole (tens of seconds for ``door.pl``): None then."""
    if isinstance(door, np.ndarray):
        return None
    observed = {atom: bool(value) for atom, value in door.items() if value is not None}
    world = program.mpe(evidence=observed, queries=hidden, knowledge=knowledge)
    true = [atom for atom, value in world.queries.items() if value]
    given, together = joint.joint_probabilities([observed, observed | dict.fromkeys(true, True)])
    return MostProbable({atom.split("(", 1)[0]: atom[atom.index("(") + 1:-1] for atom in true},
                        float(together[0] / given[0]))


def _door_evidence(table, model, likelihood, answers, i: int):
    """A door's evidence: its one-hot feature row (with the remedy's features
    unobserved), or its likelihood over the combinations under noise."""
    if likelihood is not None and likelihood[i].max() < 1.0:
        return likelihood[i]
    row = evidence(feature_codes(table.boxes[i:i + 1], model.thresholds_)[0])
    dropped = set(answers.unobserved[i])
    return {atom: (None if atom.split("(", 1)[0] in dropped else value)
            for atom, value in row.items()}


def _marginals(door) -> dict[str, np.ndarray]:
    if isinstance(door, np.ndarray):
        return {f: m[0] for f, m in marginals_of(door[None]).items()}
    # an unobserved feature (the remedy's) weighs nothing: all its values count 1
    values = {f: [door[atom_text(f, v)] for v in FEATURE_VALUES[f]] for f in FEATURES}
    return {f: np.array([1.0 if value is None else float(bool(value)) for value in row])
            for f, row in values.items()}


def _posterior(batch: BatchQuery, door, extra: Mapping[str, bool]) -> np.ndarray:
    """P(batch's queries | the door's evidence and ``extra``)."""
    if not isinstance(door, np.ndarray):
        return batch.probabilities([door | extra])[0]
    support = np.flatnonzero(door)
    joint = batch.joint_probabilities([evidence(COMBINATIONS[c]) | extra for c in support])
    weighted = door[support] @ joint
    return weighted[1:] / weighted[0]


def _feature_given_action(batch: BatchQuery) -> dict[str, np.ndarray]:
    """``prior``: P(a); per feature, ``(actions, values)`` P(f = v | a)."""
    actions = [one_hot("action", ACTIONS, a) for a in ACTIONS]
    prior = batch.joint_probabilities(actions)[:, 0]
    result = {"prior": prior}
    for f in FEATURES:
        rows = [row | {atom_text(f, v): True} for row in actions for v in FEATURE_VALUES[f]]
        joint = batch.joint_probabilities(rows)[:, 0].reshape(len(ACTIONS), -1)
        with np.errstate(invalid="ignore", divide="ignore"):
            result[f] = joint / prior[:, None]
    return result


def _theory_kinds(program: Program) -> tuple[str, ...]:
    """The handle kinds a theory defines: the ground arguments of its ``kind/1``
    heads, in clause order (read from the theory, so a theory with other kinds
    explains them; none for a theory without ``kind/1``, as ``door_paper.pl``)."""
    kinds = [str(c.head.args[0]) for c in program.db.clauses
             if getattr(c.head, "functor", None) == "kind" and len(c.head.args) == 1
             and is_ground(c.head.args[0])]
    return tuple(dict.fromkeys(kinds))


def _kind_batch(program: Program, kinds: tuple[str, ...], knowledge: str) -> BatchQuery | None:
    if not kinds:
        return None
    return BatchQuery(program, [atom_text("kind", k) for k in kinds], FEATURE_ATOMS + ACTION_ATOMS,
                      knowledge)


def _point_rules(program: Program, text: str, knowledge: str
                 ) -> tuple[list[tuple[str, str | None]], BatchQuery]:
    """The clauses for action_point/1 and for the atoms their bodies call, as
    (text, head for an action_point clause, else None), and a batch that gives
    each one's P(body) (an auxiliary atom per clause)."""
    clauses = [c for c in program.db.clauses if getattr(c.head, "functor", None)
               == "action_point"]
    called = {atom for c in clauses for atom in ATOM.findall(str(c.body))}
    clauses += [c for c in program.db.clauses if str(c.head) in called
                and c.probability is None and c.head.functor != "action_point"]
    rules = [(_clause_text(c), str(c.head) if c.head.functor == "action_point" else None)
             for c in clauses]
    helpers = "".join(f"'$doorlog_rule'({k}) :- {c.body}.\n" for k, c in enumerate(clauses))
    extended = Program.from_string(text + "\n" + helpers)
    return rules, BatchQuery(extended, [f"'$doorlog_rule'({k})" for k in range(len(clauses))],
                             FEATURE_ATOMS + ACTION_ATOMS, knowledge)


ATOM = re.compile(r"[a-z]\w*(?:\([^()]*\))?")


def _clause_text(clause) -> str:
    head = str(clause.head)
    if clause.probability is not None:
        head = f"{float(str(clause.probability)):.3g}::{head}"
    return head if str(clause.body) == "true" else f"{head} :- {clause.body}"
