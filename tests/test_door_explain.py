"""Explanations: the numbers are the model's own queries, and the deciding
feature decides."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from doorlog.door.counting import evidence
from doorlog.door.data import ACTIONS, read_table, table_from_rows
from doorlog.door.features import FEATURE_VALUES, FEATURES, feature_codes
from doorlog.door.model import DoorModel
from doorlog.door.noise import NoiseModel, door_sigmas
from doorlog.door.rows import CommandLineRows
from doorlog.door.soft import hard_answers, virtual_evidence_program
from doorlog.program import Program

ROOT = pathlib.Path(__file__).resolve().parents[1]
TABLE = read_table(ROOT / "data" / "doors.csv")
COLUMNS = [f"{box}_{end}" for box in ("door", "handle") for end in ("xmin", "ymin", "xmax",
                                                                      "ymax")]
# Hand-built doors (door box 100 x 200): a small knob-like handle at the left
# edge; a wide lever-like one at the right edge; a long vertical bar mid-door.
DOORS = {"knob": (0, 0, 100, 200, 10, 95, 18, 107),
         "lever": (0, 0, 100, 200, 70, 96, 90, 104),
         "bar": (0, 0, 100, 200, 46, 60, 54, 140)}


def hand_built(name: str):
    return table_from_rows([dict(zip(COLUMNS, DOORS[name], strict=True))], CommandLineRows(),
                           require_labels=False)


@pytest.fixture(scope="module")
def model() -> DoorModel:
    return DoorModel("door").fit(TABLE)


@pytest.mark.parametrize("name", list(DOORS))
def test_flipping_the_deciding_feature_changes_the_decision(model, name):
    door = hand_built(name)
    explanation = model.explain(door)[0]
    (a1, _), (a2, _) = explanation.actions
    assert model.predict(door)[0, 0] == a1
    feature = explanation.deciding_feature
    assert explanation.weights[feature] > 0
    # the value of that feature that speaks most for a2 over a1
    program = Program.from_string(model.program_text_)
    ratio = {v: math.log(program.query(f"{feature}({v})", {f"action({a2})": True},
                                       knowledge="ddnnf")[f"{feature}({v})"]
                         / program.query(f"{feature}({v})", {f"action({a1})": True},
                                         knowledge="ddnnf")[f"{feature}({v})"])
             for v in FEATURE_VALUES[feature]}
    codes = feature_codes(door.boxes, model.thresholds_)
    codes[0, FEATURES.index(feature)] = FEATURE_VALUES[feature].index(max(ratio, key=ratio.get))
    flipped = hard_answers(model._predictor(), codes, str)
    assert ACTIONS[flipped.action[0]] != a1


def test_the_numbers_are_direct_queries(model):
    door = TABLE.take([3])
    explanation = model.explain(door)[0]
    program = Program.from_string(model.program_text_)
    observed = {f"{f}({explanation.value(f)})": True for f in FEATURES}
    kinds = program.query("kind(_)", observed, knowledge="ddnnf")
    assert explanation.kind == pytest.approx({k[5:-1]: p for k, p in kinds.items()}, abs=1e-9)
    actions = program.query("action(_)", observed, knowledge="ddnnf")
    (a1, p1), (a2, p2) = explanation.actions
    assert (p1, p2) == pytest.approx((actions[f"action({a1})"], actions[f"action({a2})"]))
    assert p1 == pytest.approx(max(actions.values()))
    for f in FEATURES:
        atom = f"{f}({explanation.value(f)})"
        given = [program.query(atom, {f"action({a})": True}, knowledge="ddnnf")[atom]
                 for a in (a1, a2)]
        assert explanation.weights[f] == pytest.approx(math.log(given[0] / given[1]), abs=1e-9)
    prior = [program.query(f"action({a})", knowledge="ddnnf")[f"action({a})"]
             for a in (a1, a2)]
    assert explanation.prior_log_odds == pytest.approx(math.log(prior[0] / prior[1]))
    assert explanation.interaction == pytest.approx(
        math.log(p1 / p2) - explanation.prior_log_odds - sum(explanation.weights.values()))
    assert explanation.point_rules[0].rule.endswith(":- kind(lever), x_pos(right_pos)")


def test_under_noise_the_kind_posterior_is_the_virtual_evidence_query(model):
    door = TABLE.take([3])
    explanation = model.explain(door, box_sigma=0.1)[0]
    likelihood = model.feature_distribution(door, door_sigmas(door, NoiseModel.parse(0.1)))[0]
    kinds = Program.from_string(virtual_evidence_program(
        model.program_text_, likelihood, ("kind(_)",))).query(knowledge="ddnnf")
    assert explanation.kind == pytest.approx({k[5:-1]: p for k, p in kinds.items()}, abs=1e-9)
    assert 0 < explanation.features["aspect_ratio"]["big_width"] < 1
    assert sum(explanation.features["aspect_ratio"].values()) == pytest.approx(1.0)


def test_the_paper_theory_names_its_centre_rule_and_has_no_kinds():
    paper = DoorModel("door_paper").fit(TABLE)
    explanation = paper.explain(hand_built("knob"))[0]
    assert explanation.kind is None
    assert (explanation.actions[0][0], explanation.action_point) == ("turncc", "center")
    rules = [r.rule for r in explanation.point_rules]
    assert rules == ["action_point(center) :- center_point", "center_point :- action(turncc)"]


def test_notebook_table_and_bar_chart(model):
    explanation = model.explain(hand_built("lever"))[0]
    page = explanation._repr_html_()
    assert page.count("<tr>") == 1 + len(FEATURES) and "weight for" in page
    axis = explanation.plot()
    assert [bar.get_width() for bar in axis.patches] == pytest.approx(
        [explanation.weights[f] for f in FEATURES])
    assert explanation.to_dict()["deciding_feature"] == explanation.deciding_feature
    assert np.isfinite(explanation.prior_log_odds)


def test_the_most_probable_explanation_is_a_world_of_the_hidden_atoms(model):
    explanation = model.explain(hand_built("knob"))[0]
    mpe = explanation.mpe
    assert set(mpe.values) == {"kind", "action", "action_point"}
    # its probability is that of its values together, given the features
    features = _observed(model, hand_built("knob"))
    together = Program.from_string(model.program_text_ + "\nboth :- kind(K), action(A), "
                                   "action_point(P), K = " + mpe.values["kind"] + ", A = "
                                   + mpe.values["action"] + ", P = " + mpe.values["action_point"]
                                   + ".").query(["both"], evidence=features)["both"]
    assert mpe.probability == pytest.approx(together, abs=1e-12)
    assert mpe.probability <= explanation.kind[mpe.values["kind"]] + 1e-12
    assert mpe.values["action"] == explanation.actions[0][0]  # a clear knob: no conflict
    assert "most probable explanation" in explanation.text()


def test_the_paper_theory_explains_a_knob_as_turned_at_its_centre():
    paper = DoorModel("door_paper").fit(TABLE)
    mpe = paper.explain(hand_built("knob"))[0].mpe
    assert mpe.values == {"action": "turncc", "action_point": "center"}


def test_under_noise_no_mpe_is_given(model):
    assert model.explain(hand_built("knob"), box_sigma=0.1)[0].mpe is None


def _observed(model, table):
    codes = feature_codes(table.boxes, model.thresholds_)[0]
    return {atom: bool(value) for atom, value in evidence(codes).items()}


def test_the_kinds_are_read_from_the_theory(tmp_path):
    """A theory whose kind/1 has other values (door.pl with ``slide`` renamed) is
    explained with its own kinds, each the theory's own query."""
    text = (ROOT / "src" / "doorlog" / "theories" / "door.pl").read_text(encoding="utf-8")
    theory = tmp_path / "renamed.pl"
    theory.write_text(text.replace("kind(slide)", "kind(sliding)"), encoding="utf-8")
    model = DoorModel(str(theory)).fit(TABLE)
    explanation = model.explain(hand_built("bar"))[0]
    assert list(explanation.kind) == ["lever", "knob", "pull", "push", "sliding"]
    observed = {f"{f}({explanation.value(f)})": True for f in FEATURES}
    sliding = Program.from_string(model.program_text_).query(
        "kind(sliding)", observed, knowledge="ddnnf")["kind(sliding)"]
    assert explanation.kind["sliding"] == pytest.approx(sliding, abs=1e-9)
    assert sum(explanation.kind.values()) == pytest.approx(1.0)
    assert explanation.mpe.values["kind"] in explanation.kind
