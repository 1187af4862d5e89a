"""The E-step's two passes (plain Python and numpy) learn the same weights.

A learner picks the plain pass for small groups so that a small job never
imports numpy; both must agree to rounding, so each test forces one and
then the other on the same task.
"""

from __future__ import annotations

import math
import os
import random
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, shared_dir
from hypothesis import given, settings
from test_lfi import random_task

from doorlog import DoorlogError, Program
from doorlog.kc.flat import FlatCircuit
from doorlog.kc.nnf import NNF
from doorlog.kc.plain import PlainCircuit
from doorlog.lfi import learn

TASKS = {
    "coins": ("t(_)::heads(c1). t(_)::heads(c2).",
              [{"heads(c1)": a, "heads(c2)": b} for a, b in
               ((True, False), (True, True), (False, True), (True, False), (True, False))]),
    "hidden_cause": ("t(_)::cause. t(_)::effect :- cause. 0.1::effect :- \\+ cause.",
                     [{"effect": True}] * 6 + [{"effect": False}] * 4),
    "long_body": ("t(_)::a. t(_)::b. t(_)::c :- a, b. t(_)::c :- \\+ a, b. t(_)::d :- c.",
                  [{"c": True, "d": True}, {"c": False}, {"a": True, "d": False},
                   {"b": True, "d": True}, {"a": False, "c": True, "d": True}]),
    "fixed_head_ad": ("0.2::color(red); t(_)::color(green); t(_)::color(blue).\n"
                      "t(_)::bright :- color(green). t(_)::bright.",
                      [{"color(red)": True, "bright": False}, {"color(green)": True},
                       {"bright": True}, {"color(blue)": True, "bright": True},
                       {"color(green)": False, "bright": False}]),
    "unreached_heads": ("t(0.2)::c(a); t(0.3)::c(b); t(0.5)::c(d).",
                        [{"c(a)": True}, {"c(a)": False}, {"c(a)": False}]),
    "per_binding": ("t(_, X)::calls(X) :- alarm, person(X). t(_)::alarm. "
                    "person(p1). person(p2).",
                    [{"calls(p1)": True, "calls(p2)": False}, {"calls(p2)": True},
                     {"alarm": False}, {"calls(p1)": True, "alarm": True}]),
    "impossible": ("t(_)::a. t(_)::b :- a. c :- fail.",
                   [{"a": True, "b": True}, {"c": True}, {"b": True, "a": False},
                    {"a": False}]),
}


def both(program: str, examples, **options):
    return [learn(Program.from_string(program), examples, backend=backend, **options)
            for backend in ("plain", "numpy")]


def assert_same(plain, array, tolerance: float = 1e-12) -> None:
    assert plain.iterations == array.iterations
    assert plain.weights.keys() == array.weights.keys()
    for name, value in plain.weights.items():
        assert value == pytest.approx(array.weights[name], abs=tolerance), name
    assert plain.log_likelihoods == pytest.approx(array.log_likelihoods, rel=1e-12)
    assert plain.skipped == array.skipped
    assert plain.unsupported == array.unsupported


@pytest.mark.parametrize("name", sorted(TASKS))
def test_both_passes_learn_the_same_weights_in_the_same_iterations(name):
    program, examples = TASKS[name]
    assert_same(*both(program, examples, seed=3, min_improvement=1e-9))


def test_the_impossible_example_is_found_and_named_by_both_passes():
    program, examples = TASKS["impossible"]
    plain, array = both(program, examples, seed=1)
    assert [s.example for s in plain.skipped] == ["example 2", "example 3"]
    assert plain.skipped == array.skipped


def test_fully_observed_coins_get_their_frequencies_in_one_step_either_way():
    program, examples = TASKS["coins"]
    for result in both(program, examples, seed=3):
        assert result.iterations == 2  # a second step changes nothing
        assert list(result.weights.values()) == pytest.approx([0.8, 0.4], abs=1e-15)


@pytest.mark.parametrize("task", ["coins_full", "action_ad_full", "shared_param_full",
                                  "alarm_partial", "door_nb_partial"])
def test_both_passes_agree_on_the_shared_tasks(task):
    folder = shared_dir("lfi")
    plain, array = (learn(folder / f"{task}.pl", folder / f"{task}.ev", seed=1,
                          backend=backend) for backend in ("plain", "numpy"))
    assert_same(plain, array)


@settings(max_examples=30, deadline=None)
@given(random_task())
def test_both_passes_agree_on_random_programs(task):
    text, examples, seed = task
    try:
        plain, array = both(text, examples, seed=seed, max_iter=12,
                            min_improvement=-math.inf)
    except DoorlogError:  # e.g. every example impossible: both must refuse alike
        with pytest.raises(DoorlogError):
            learn(Program.from_string(text), examples, seed=seed, max_iter=12,
                  backend="numpy")
        return
    # A parameter whose body the learning makes nearly impossible (f0 -> 3e-5 in 12 steps
    # under `h1 :- f0, f1`) is a ratio of two tiny expected counts, P(x | e) - p (1 - P(B | e))
    # over P(B | e): the passes' rounding, 1e-16 in each, differs there by 1e-16 / P(B | e),
    # seen up to 2e-9.  Such a parameter barely moves the likelihood, which must still agree
    # to 1e-12.
    assert_same(plain, array, tolerance=1e-6)


def test_an_unknown_backend_is_refused():
    with pytest.raises(DoorlogError, match="backend must be one of auto, plain, numpy"):
        learn(Program.from_string("t(_)::a."), [{"a": True}], backend="fast")


def test_the_plain_circuit_matches_the_flat_one_row_by_row():
    # (x0 or x1) and (x1 or x2), smoothed by hand: a small d-DNNF over three variables
    nnf = NNF()
    x = [(nnf.literal(v, False), nnf.literal(v, True)) for v in range(3)]
    either = nnf.disjoin([nnf.conjoin([x[1][1], nnf.disjoin([x[0][0], x[0][1]]),
                                       nnf.disjoin([x[2][0], x[2][1]])]),
                          nnf.conjoin([x[1][0], x[0][1], x[2][1]])])
    rng = random.Random(5)
    rows = [[rng.random() for _ in range(3)] for _ in range(6)] + [[0.0, 0.0, 0.5]]
    log1 = [[math.log(w) if w else -math.inf for w in row] for row in rows]
    log0 = [[math.log(1 - w) for w in row] for row in rows]
    plain = PlainCircuit(nnf, {"f": either}, 3)
    log_z, marginals = plain.log_marginals(log1, log0, plain.roots["f"])
    for row, z, m in zip(rows[:-1], log_z, marginals, strict=False):
        a, b, c = row
        count = b * 1.0 * 1.0 + (1 - b) * a * c  # the two disjoint parts
        assert z == pytest.approx(math.log(count), rel=1e-13)
        assert m == pytest.approx([(b * a + (1 - b) * a * c) / count, b / count,
                                   (b * c + (1 - b) * a * c) / count], rel=1e-12)
    assert log_z[-1] == -math.inf and all(math.isnan(v) for v in marginals[-1])
    flat = FlatCircuit.from_nnf(nnf, {"f": either}, 3)
    flat_z, flat_m = flat.log_marginals(np.array(log1), np.array(log0), flat.roots["f"])
    assert log_z[:-1] == pytest.approx(list(flat_z[:-1]), rel=1e-15)
    assert np.allclose(marginals[:-1], flat_m[:-1], rtol=1e-15, atol=0.0)


def test_a_small_doorlog_lfi_and_learn_import_no_numpy(tmp_path):
    (tmp_path / "m.pl").write_text("t(_)::a. t(_)::b :- a.\n")
    (tmp_path / "e.ev").write_text("evidence(a, true).\nevidence(b, false).\n---\n"
                                   "evidence(b, true).\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    for command in (["lfi", "m.pl", "e.ev"], ["learn", "m.pl", "e.ev", "-q"]):
        result = subprocess.run([sys.executable, "-X", "importtime", "-m", "doorlog.cli",
                                 *command], cwd=tmp_path, env=env, capture_output=True,
                                text=True, timeout=120)
        assert result.returncode == 0, result.stderr
        imported = {line.rsplit("|", 1)[-1].strip() for line in result.stderr.splitlines()
                    if line.startswith("import time:")}
        assert "doorlog.lfi.learner" in imported and "numpy" not in imported, command

